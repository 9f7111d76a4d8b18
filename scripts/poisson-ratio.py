#!/usr/bin/python3
"""Poisson's ratio of the UCS test against the stiffness ratio alpha and the specimen
size (docs/validation.md, "Poisson's ratio: what this model can reach").

    scripts/poisson-ratio.py --out DIR [--hfdem build/hfdem] [--jobs N]
                             [--alphas 0.1,0.25,0.55,0.7,1.0] [--table-only]
                             [--extra-runs DIR/ucs-A=A:100x200,...]

Runs examples/calibration/ucs-A.toml with rock.stiffness_ratio = each alpha, and
ucs-B.toml at its own alpha, into DIR/<model>-<W>x<H>-alpha<alpha>[-elastic]/ (one
thread each, `--jobs` at a time): the calibration test itself on 50 x 100 mm, and an
elastic test (bonds that cannot break, 0.25 /s, half the automatic time step, stopped
at 0.03 % strain, secants over 20-60 % of the final stress) on 50 x 100 and
100 x 200 mm. Then prints a Markdown table: per run the particles, E from the platens and from the gauge region,
nu from the edge particles and from the gauge region, each also read as plane strain
(nu / (1 + nu)), beside the affine value of an isotropic disk fabric,
(1 - alpha) / (3 + alpha). `--extra-runs` adds finished runs made elsewhere (the 100 x
200 mm runs of scripts/validation-tables.py) to the table, as PATH=MODEL:WxH.
"""

import argparse
import concurrent.futures
import pathlib
import sys

from calibration_runs import run_case, summary_of

ROOT = pathlib.Path(__file__).resolve().parent.parent
CASES = ROOT / "examples" / "calibration"
ALPHA = {"A": 0.55, "B": 0.7}  # the source's stiffness ratios


def affine(alpha):
    """The 2D Poisson's ratio of an affinely strained isotropic fabric of normal and
    shear springs, k_s = alpha k_n."""
    return (1.0 - alpha) / (3.0 + alpha)


# Elastic mode: bonds too strong to break and a short test, so that the secants read
# the intact packing alone (in the calibration mode microcracks form within the fit's
# range of 10-50 % of the peak, the more the smaller alpha). Half the automatic time
# step: at the default time.safety_factor of 0.8 the 100 x 200 mm model-A specimen at
# alpha >= 0.55 with unbreakable bonds grows a vibration from round-off within
# 0.2-0.6 ms (docs/validation.md); at 0.4 it does not. The test stops at 0.03 % strain
# and the secants run from 20 to 60 % of that stress (0.006-0.018 % strain), at a
# quarter of the calibration's strain rate: the stress wave of the platen's start
# (rho c v, about 0.7 MPa at 0.25 /s on 200 mm) stays well below the fit's 4 MPa low end.
ELASTIC = ["--set", "rock.tensile_strength_mpa=1e5", "--set", "rock.shear_strength_mpa=1e6",
           "--set", "loading.max_strain=0.0003", "--set", "loading.strain_rate_per_s=0.25",
           "--set", "loading.elastic_fit_low=0.2", "--set", "loading.elastic_fit_high=0.6",
           "--set", "time.safety_factor=0.4"]
SIZES = {"50x100": ["--set", "specimen.width_mm=50", "--set", "specimen.height_mm=100"],
         "100x200": []}


def plan(alphas):
    """(name, case file, --set arguments, model, size, alpha, mode) of each run."""
    runs = []
    for model in "AB":
        for mode in ["calibration", "elastic"]:
            for size in SIZES:
                if size == "100x200" and mode == "calibration":
                    continue  # scripts/validation-tables.py runs those (--extra-runs)
                for alpha in alphas if model == "A" else [ALPHA["B"]]:
                    name = f"{model}-{size}-alpha{alpha:g}" + ("-elastic" if mode == "elastic"
                                                                 else "")
                    extra = SIZES[size] + ["--set", f"rock.stiffness_ratio={alpha:g}"]
                    extra += ELASTIC if mode == "elastic" else []
                    runs.append((name, CASES / f"ucs-{model}.toml", extra, model, size, alpha,
                                 mode))
    return runs


def cell(value, digits):
    return "-" if value is None else f"{value:.{digits}f}"


def table(rows):
    out = ["| model | specimen (mm) | alpha | test | particles | E platens (GPa) | E gauge (GPa) | "
           "nu edge | nu gauge | affine | nu edge, plane strain | nu gauge, plane strain | "
           "wall time |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for model, size, alpha, mode, s in rows:
        if s is None:
            out.append(f"| {model} | {size} | {alpha:g} | {mode} | (not run) |" + " |" * 8)
            continue
        edge, gauge = s.get("specimen_poisson_ratio"), s.get("specimen_poisson_ratio_gauge")
        strain = [None if v is None else v / (1.0 + v) for v in (edge, gauge)]
        out.append(f"| {model} | {size.replace('x', ' x ')} | {alpha:g} | {mode} | "
                   f"{s['particles']:,} | "
                   f"{cell(s.get('specimen_young_modulus_gpa'), 2)} | "
                   f"{cell(s.get('specimen_young_modulus_gauge_gpa'), 2)} | {cell(edge, 3)} | "
                   f"{cell(gauge, 3)} | {affine(alpha):.3f} | {cell(strain[0], 3)} | "
                   f"{cell(strain[1], 3)} | {s['wall_time_s']:,.0f} s |")
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--hfdem", type=pathlib.Path, default=ROOT / "build" / "hfdem")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--alphas", default="0.1,0.25,0.55,0.7,1.0")
    parser.add_argument("--extra-runs", default="")
    parser.add_argument("--table-only", action="store_true")
    args = parser.parse_args()
    runs = plan([float(a) for a in args.alphas.split(",") if a])
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        def one(run):
            name, case, extra = run[:3]
            return name, run_case(args.hfdem, case, args.out / name, 1, extra)
        # The short elastic runs first.
        runs.sort(key=lambda r: r[6] != "elastic")
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for name, how in pool.map(one, runs):
                print(f"[poisson-ratio] {name}: {how}", file=sys.stderr)
    rows = [(model, size, alpha, mode, summary_of(args.out / name))
            for name, _, _, model, size, alpha, mode in runs]
    for item in filter(None, args.extra_runs.split(",")):
        path, label = item.split("=")
        model, size = label.split(":")
        rows.append((model, size, ALPHA[model], "calibration", summary_of(pathlib.Path(path))))
    rows.sort(key=lambda r: (r[0], r[3], r[1] != "50x100", r[2]))
    print(table(rows))


if __name__ == "__main__":
    main()
