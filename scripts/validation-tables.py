#!/usr/bin/python3
"""The calibration tables of docs/validation.md, from runs of examples/calibration.

    scripts/validation-tables.py --out DIR [--hfdem build/hfdem] [--jobs N]
                                 [--threads T] [--only ucs-A,brazilian-B,...] [--table-only]

Runs each calibration case (UCS, Brazilian and permeability tests of models A and B, and
the permeability tests again under the reference confinement, 10 / 5 MPa) with the given
hfdem program into DIR/<name>/, `--jobs` at a time with `--threads` each (default 1 and
1), then prints the Markdown tables of docs/validation.md ("Calibration" and
"Permeability") with each run's wall time. A run whose summary.json is complete (not
interrupted) is not run again and an unfinished one continues from its checkpoint
(`hfdem run --resume`; scripts/calibration_runs.py), so the script continues an
interrupted set and `--table-only` prints the tables of the runs there are.
"""

import argparse
import concurrent.futures
import pathlib
import subprocess
import sys

from calibration_runs import run_case, summary_of

ROOT = pathlib.Path(__file__).resolve().parent.parent
CASES = ROOT / "examples" / "calibration"
CONFINED = ["--set", "confinement.stress_x_mpa=10", "--set", "confinement.stress_y_mpa=5"]

# name: (case file, extra arguments of `hfdem run`)
RUNS = {
    "ucs-A": ("ucs-A.toml", []),
    "ucs-B": ("ucs-B.toml", []),
    "brazilian-A": ("brazilian-A.toml", []),
    "brazilian-B": ("brazilian-B.toml", []),
    "permeability-A": ("permeability-A.toml", []),
    "permeability-B": ("permeability-B.toml", []),
    "permeability-A-confined": ("permeability-A.toml", CONFINED),
    "permeability-B-confined": ("permeability-B.toml", CONFINED),
}

# The source's Table 1 targets and its models' values (Shimizu et al. 2011):
# (label, summary key, target, source A, source B, digits)
PROPERTIES = [
    ("UCS (MPa)", "ucs_mpa", 200.0, 199.5, 199.9, 1),
    ("Young's modulus, platens (GPa)", "specimen_young_modulus_gpa", 70.0, 70.3, 70.2, 1),
    ("Young's modulus, gauge region (GPa)", "specimen_young_modulus_gauge_gpa", 70.0, 70.3,
     70.2, 1),
    ("Poisson's ratio, edge particles", "specimen_poisson_ratio", 0.25, 0.254, 0.248, 3),
    ("Poisson's ratio, gauge region", "specimen_poisson_ratio_gauge", 0.25, 0.254, 0.248, 3),
    ("Brazilian tensile strength (MPa)", "tensile_strength_mpa", 10.0, 10.2, 10.2, 2),
]


def run_one(hfdem, out, name, threads):
    case, extra = RUNS[name]
    return name, run_case(hfdem, CASES / case, out / name, threads, extra)


def number(summary, key, digits):
    value = summary.get(key) if summary else None
    return "-" if value is None else f"{value:,.{digits}f}"


def diff(summary, key, reference):
    value = summary.get(key) if summary else None
    return "-" if value is None else f"{100.0 * (value / reference - 1.0):+.0f} %"


def calibration_table(runs):
    rows = ["| property | target (lab) | source A | hfdem A | diff | source B | hfdem B | diff |",
            "|---|---|---|---|---|---|---|---|"]
    for label, key, target, source_a, source_b, digits in PROPERTIES:
        test = "brazilian" if key == "tensile_strength_mpa" else "ucs"
        a, b = runs.get(f"{test}-A"), runs.get(f"{test}-B")
        rows.append(f"| {label} | {target:.{digits}f} | {source_a:.{digits}f} | "
                    f"{number(a, key, digits)} | {diff(a, key, target)} | "
                    f"{source_b:.{digits}f} | {number(b, key, digits)} | "
                    f"{diff(b, key, target)} |")
    return "\n".join(rows)


def specimen_lines(runs):
    parts, times = [], []
    for name in ["ucs-A", "ucs-B", "brazilian-A", "brazilian-B"]:
        s = runs.get(name)
        if s is None:
            continue
        parts.append(f"{name} {s['particles']:,} particles (porosity "
                     f"{100.0 * s['porosity']:.2f} %)")
        times.append(f"{name} {s['wall_time_s']:,.0f} s")
    return (f"Specimens: {', '.join(parts)}.\nWall times ({'; '.join(times)}), threads: "
            f"{', '.join(sorted({str(s['threads']) for s in runs.values() if s}))}.")


def permeability_table(runs):
    rows = ["| case | particles | domains | k (m^2) | k before settling | lattice estimate | "
            "steady after (fluid time) | imbalance | balance error | wall time |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for name, label in [("permeability-A", "A, unconfined"), ("permeability-B", "B, unconfined"),
                        ("permeability-A-confined", "A, 10 / 5 MPa"),
                        ("permeability-B-confined", "B, 10 / 5 MPa")]:
        s = runs.get(name)
        if s is None:
            continue
        k = f"{s['permeability_m2']:.3g}"
        rows.append(f"| {label} | {s['particles']:,} | {s['domains']:,} | "
                    f"{k if 'confined' in name else '**' + k + '**'} | {s['permeability_before_settling_m2']:.3g} | "
                    f"{s['lattice_estimate_m2']:.3g} | {s['time_to_steady_state_s']:,.0f} s | "
                    f"{s['flow_imbalance_relative']:.0e} | "
                    f"{s['fluid_balance_relative_error']:.0e} | {s['wall_time_s']:,.0f} s |")
    steps = [f"{name} {s['coupled_steps']:,} coupled"
             + (f", {s['confinement_steps']:,} confinement" if s['confinement_steps'] else "")
             for name, s in runs.items() if name.startswith("permeability") and s]
    return "\n".join(rows) + (f"\n\nSteps: {'; '.join(steps)}." if steps else "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--hfdem", type=pathlib.Path, default=ROOT / "build" / "hfdem")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--only", default=",".join(RUNS))
    parser.add_argument("--table-only", action="store_true")
    args = parser.parse_args()
    names = [n for n in args.only.split(",") if n]
    unknown = [n for n in names if n not in RUNS]
    if unknown:
        sys.exit(f"unknown runs {unknown}; known: {', '.join(RUNS)}")
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        # The longest first, so that the parallel runs end together.
        order = sorted(names, key=lambda n: ["ucs-B", "permeability-B-confined", "ucs-A"]
                       .index(n) if n in ["ucs-B", "permeability-B-confined", "ucs-A"] else 3)
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for name, how in pool.map(lambda n: run_one(args.hfdem, args.out, n, args.threads),
                                      order):
                print(f"[validation-tables] {name}: {how}", file=sys.stderr)
    version = subprocess.run([str(args.hfdem), "--version"], capture_output=True, text=True)
    runs = {name: summary_of(args.out / name) for name in RUNS}
    print(f"Program: {version.stdout.strip()}\n")
    print(calibration_table(runs) + "\n")
    print(specimen_lines(runs) + "\n")
    print(permeability_table(runs))


if __name__ == "__main__":
    main()
