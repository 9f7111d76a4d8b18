#!/usr/bin/python3
"""Writes the case files of the one-factor-at-a-time sensitivity study (docs/sensitivity.md).

Each case is a reference case (examples/reference) with one modelling choice changed
and everything else as it is there; run them with

    hfdem cases --cases-dir DIR --out OUT --jobs 2 --threads 1

The reference runs themselves (the baselines) are examples/reference/<case>.toml.
Usage: scripts/sensitivity-cases.py DIR [--cases A1-low,A1-high] [--factors a,b,...]
"""

import argparse
import pathlib
import re
import sys

REPO = pathlib.Path(__file__).resolve().parent.parent

# name: (what it varies, {"table.key": TOML value}). The rate factors raise the time
# limit in proportion, so that the run still reaches the measurement point.
FACTORS = {
    "gs-0.01": ("separation limit g_s = 0.01 r_min (a separated pair no longer adjoins: "
                "the domains on both sides merge)",
                {"fluid.separation_limit_fraction": "0.01"}),
    "gs-0.1": ("separation limit g_s = 0.1 r_min", {"fluid.separation_limit_fraction": "0.1"}),
    "R-300": ("pressurizing rate R = 300 MPa/s",
              {"injection.pressurizing_rate_mpa_s": "300.0", "injection.max_time_s": "0.67"}),
    "R-100": ("pressurizing rate R = 100 MPa/s",
              {"injection.pressurizing_rate_mpa_s": "100.0", "injection.max_time_s": "2.0"}),
    "R-100-s100": ("pressurizing rate R = 100 MPa/s with density scaling 100",
                   {"injection.pressurizing_rate_mpa_s": "100.0", "injection.max_time_s": "2.0",
                    "time.density_scaling": "100.0"}),
    "R-100-s16": ("pressurizing rate R = 100 MPa/s with density scaling 16",
                  {"injection.pressurizing_rate_mpa_s": "100.0", "injection.max_time_s": "2.0",
                   "time.density_scaling": "16.0"}),
    "sigma0-3": ("closure stress sigma_0 = 3 MPa", {"fluid.closure_stress_mpa": "3.0"}),
    "sigma0-12": ("closure stress sigma_0 = 12 MPa", {"fluid.closure_stress_mpa": "12.0"}),
    "w0-calibrated": ("model A's w0 from the permeability test, 7.909e-7 m",
                      {"fluid.zero_load_aperture_m": "7.909e-7"}),
    "pore-porosity": ("the literal E18 pore capacity V_p = phi V_r",
                      {"fluid.pore_capacity": '"porosity"'}),
    "ring-min": ("the borehole ring of the finest disks (r >= r_min)",
                 {"specimen.borehole_ring": '"min_radius"'}),
    "semi-implicit": ("the semi-implicit dashpots (the previous default scheme)",
                      {"damping.scheme": '"semi_implicit"'}),
    "s16": ("density scaling 16", {"time.density_scaling": "16.0"}),
}


def with_value(text, dotted, value):
    """The TOML text with `key = value` in [table]: replaced where the key is, else
    added after the table's header."""
    table, key = dotted.rsplit(".", 1)
    lines = text.split("\n")
    header = f"[{table}]"
    try:
        start = lines.index(header)
    except ValueError:
        sys.exit(f"sensitivity-cases: no table {header} in the case")
    end = next((k for k in range(start + 1, len(lines)) if lines[k].startswith("[")), len(lines))
    pattern = re.compile(rf"^{re.escape(key)}\s*=")
    for k in range(start + 1, end):
        if pattern.match(lines[k]):
            lines[k] = f"{key} = {value}"
            return "\n".join(lines)
    lines.insert(start + 1, f"{key} = {value}")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--cases", default="A1-low,A1-high")
    parser.add_argument("--factors", default=",".join(FACTORS))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for case in args.cases.split(","):
        base = (REPO / "examples" / "reference" / f"{case}.toml").read_text()
        for name in args.factors.split(","):
            if name not in FACTORS:
                sys.exit(f"sensitivity-cases: unknown factor {name!r}; known: {', '.join(FACTORS)}")
            what, values = FACTORS[name]
            text = base
            for dotted, value in values.items():
                text = with_value(text, dotted, value)
            title = f'title = "Sensitivity: {case} with {what}"'
            text = re.sub(r"^title = .*$", title, text, count=1, flags=re.M)
            header = (f"# Sensitivity study (docs/sensitivity.md): reference case {case} with one "
                      f"choice changed:\n# {what}\n# ({', '.join(f'{k} = {v}' for k, v in values.items())}); "
                      f"written by scripts/sensitivity-cases.py.\n")
            (args.out / f"{case}-{name}.toml").write_text(header + text)


if __name__ == "__main__":
    main()
