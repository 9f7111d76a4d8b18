#!/usr/bin/python3
"""Tabulates finished hydrofrac runs (docs/sensitivity.md, docs/results.md).

    scripts/study-table.py OUT_DIR RUN_DIR... [--copy RESULTS_DIR]

Reads RUN_DIR/summary.json of each run (a `hfdem run` or `hfdem cases` output folder)
and writes OUT_DIR/table.md and OUT_DIR/table.csv: per run the pressures, whether the
breakdown is confirmed, the crack counts, energies and length, the azimuth at the
source's measurement point (the fluid at the boundary; at the run's end where the fluid
never got there, marked), the saturated area at initiation, the time from initiation
to the fluid at the boundary, the mean crack aperture then, the steps, the wall time
and why the run stopped. With --copy, each run's summary.json and cracks.csv (and
timeseries.csv when under 1 MB) go to RESULTS_DIR/<run name>/ (with --case-file-dir,
the summary names the case file where the repository keeps it).
"""

import argparse
import csv
import json
import math
import pathlib
import shutil
import sys

COLUMNS = [
    # (csv name, markdown header, decimals or None for text)
    ("run", "run", None),
    ("initiation_mpa", "initiation (MPa)", 2),
    ("breakdown_mpa", "breakdown (MPa)", 2),
    ("breakdown_confirmed", "confirmed", None),
    ("measured_at", "measured at", None),
    ("cracks_tensile", "tensile", 0),
    ("cracks_shear", "shear", 0),
    ("energy_tensile_j", "tensile energy (J)", 3),
    ("energy_shear_j", "shear energy (J)", 3),
    ("crack_length_mm", "crack length (mm)", 1),
    ("azimuth_deg", "azimuth (deg)", 1),
    ("saturated_at_initiation_mm2", "saturated at initiation (mm^2)", 0),
    ("initiation_to_boundary_ms", "initiation to fluid at boundary (ms)", 2),
    ("aperture_at_boundary_um", "aperture there (um)", 2),
    ("steps", "steps", 0),
    ("wall_time_s", "wall time (s)", 0),
    ("stop_reason", "stop reason", None),
]


def number(value):
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def row_of(run_dir):
    s = json.loads((run_dir / "summary.json").read_text())
    milestones = s.get("milestones") or {}
    at = milestones.get("fluid_at_boundary")
    measured = "fluid at boundary"
    if not at:
        at = milestones.get("end") or {}
        measured = "end (fluid not at boundary)"
    initiation = number(s.get("crack_initiation_time_s"))
    boundary = number(s.get("fluid_at_boundary_time_s"))
    aperture = number(s.get("mean_crack_aperture_at_boundary_mm"))
    confirmed = s.get("breakdown_confirmed")
    return {
        "run": run_dir.name,
        "initiation_mpa": number(s.get("crack_initiation_pressure_mpa")),
        "breakdown_mpa": number(s.get("breakdown_pressure_mpa")),
        "breakdown_confirmed": "" if confirmed is None else ("yes" if confirmed else "no (censored)"),
        "measured_at": measured,
        "cracks_tensile": number(at.get("cracks_tensile", s.get("cracks_tensile"))),
        "cracks_shear": number(at.get("cracks_shear", s.get("cracks_shear"))),
        "energy_tensile_j": number(at.get("crack_energy_tensile_j", s.get("crack_energy_tensile_j"))),
        "energy_shear_j": number(at.get("crack_energy_shear_j", s.get("crack_energy_shear_j"))),
        "crack_length_mm": number(at.get("total_crack_length_mm", s.get("total_crack_length_mm"))),
        "azimuth_deg": number(s.get("fracture_azimuth_deg")),
        "saturated_at_initiation_mm2": number(s.get("saturated_area_at_initiation_mm2")),
        "initiation_to_boundary_ms": (1000.0 * (boundary - initiation)
                                      if boundary is not None and initiation is not None else None),
        "aperture_at_boundary_um": 1000.0 * aperture if aperture is not None else None,
        "steps": number(s.get("steps")),
        "wall_time_s": number(s.get("wall_time_s")),
        "stop_reason": s.get("stop_reason", ""),
    }


def cell(value, decimals):
    if value is None or value == "":
        return "-"
    if decimals is None:
        return str(value).replace("|", "\\|")
    if isinstance(value, float) and not math.isfinite(value):
        return "-"
    return f"{value:,.{decimals}f}" if decimals == 0 else f"{value:.{decimals}f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("runs", type=pathlib.Path, nargs="+")
    parser.add_argument("--copy", type=pathlib.Path)
    parser.add_argument("--case-file-dir", default=None,
                        help="with --copy: the copied summary's case_file becomes "
                             "CASE_FILE_DIR/<the file's name> (where the case lives in the "
                             "repository, not where the run read it)")
    args = parser.parse_args()
    rows = []
    for run in args.runs:
        if not (run / "summary.json").exists():
            print(f"study-table: {run} has no summary.json: left out", file=sys.stderr)
            continue
        rows.append(row_of(run))
        if args.copy:
            target = args.copy / run.name
            target.mkdir(parents=True, exist_ok=True)
            for name in ("cracks.csv", "timeseries.csv"):
                source = run / name
                if source.exists() and (name != "timeseries.csv" or source.stat().st_size < 1 << 20):
                    shutil.copyfile(source, target / name)
            summary = json.loads((run / "summary.json").read_text(), object_pairs_hook=dict)
            if args.case_file_dir is not None and "case_file" in summary:
                summary["case_file"] = f"{args.case_file_dir}/{pathlib.Path(summary['case_file']).name}"
            (target / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "table.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([c[0] for c in COLUMNS])
        for r in rows:
            writer.writerow(["" if r[c[0]] is None else r[c[0]] for c in COLUMNS])
    lines = ["| " + " | ".join(c[1] for c in COLUMNS) + " |",
             "|" + "|".join("---" if c[2] is None else "---:" for c in COLUMNS) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(cell(r[c[0]], c[2]) for c in COLUMNS) + " |")
    (args.out / "table.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
