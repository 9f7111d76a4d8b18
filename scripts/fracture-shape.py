#!/usr/bin/python3
"""The shape of a hydrofrac run's fracture: planar or wavy, single or branched
(docs/results.md, claim 7).

    scripts/fracture-shape.py [--bin-mm B] [--gap-mm G] RUN_DIR...

RUN_DIR holds a run's summary.json (its `case_file`, its `fracture_azimuth_deg`) and
cracks.csv: a run folder or its copy under results/. The borehole centre is the centre
of the case's specimen (specimen.width_mm x height_mm from the origin: the hydrofrac
specimen's borehole is at its centre); the case file is read from the path in
summary.json, taken from the repository root when it is relative.

Only the cracks of the injection count (time_since_injection_s >= 0), up to the
measurement point (summary.json's fluid_at_boundary_step; all of them in a run whose
fluid never reached the boundary), as the summary's counts. Each crack
centre is put in the fracture's frame: u along the fracture azimuth from the borehole
centre, v across it. Along u the fracture is cut into bins of B mm (default 5, about
two particle diameters) on each side of the hole; in a bin, the cracks' v values,
sorted, split into strands wherever two neighbours are more than G mm apart (default
5: about two bond widths; cracks of one strand touch). Per run it prints:
- strands per bin: the mean over the occupied bins (1 for a single fracture);
- branched bins: the share of the occupied bins with two or more strands;
- rms offset: the root mean square of v over the cracks (mm), the fracture's
  departure from the straight line through the centre at its azimuth;
- tortuosity: for each wing, the length of the polyline through the main strand's
  (most cracks) mean v of each bin, over the wing's span along u; the mean of the two
  wings (1 for a straight fracture).
"""

import argparse
import csv
import json
import math
import os
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


class InputError(Exception):
    pass


def read_json(path):
    try:
        with open(path) as stream:
            return json.load(stream)
    except (OSError, ValueError) as error:
        raise InputError("{}: {}".format(path, error))


def specimen_centre(summary, run_dir):
    case_file = summary.get("case_file")
    if not case_file:
        raise InputError("{}/summary.json: no 'case_file'".format(run_dir))
    path = case_file if os.path.isabs(case_file) else os.path.join(REPO, case_file)
    if tomllib is None:
        raise InputError("reading {} needs Python 3.11 (tomllib)".format(path))
    try:
        with open(path, "rb") as stream:
            specimen = tomllib.load(stream).get("specimen", {})
    except (OSError, ValueError) as error:
        raise InputError("{}: {}".format(path, error))
    for key in ("width_mm", "height_mm"):
        if not isinstance(specimen.get(key), (int, float)):
            raise InputError("{}: key 'specimen.{}' missing or not a number".format(path, key))
    return 0.5 * specimen["width_mm"], 0.5 * specimen["height_mm"]


def injection_cracks(run_dir, last_step):
    path = os.path.join(run_dir, "cracks.csv")
    try:
        with open(path, newline="") as stream:
            rows = list(csv.DictReader(stream))
    except OSError as error:
        raise InputError("{}: {}".format(path, error))
    points = []
    for line, row in enumerate(rows, start=2):
        if row.get("time_since_injection_s", "") == "":
            continue  # a crack of the confinement, before the injection
        try:
            if float(row["time_since_injection_s"]) >= 0.0 and (
                    last_step is None or int(row["step"]) <= last_step):
                points.append((float(row["x_mm"]), float(row["y_mm"])))
        except (KeyError, ValueError):
            raise InputError("{} line {}: expected numbers in columns step, x_mm, y_mm, "
                             "time_since_injection_s".format(path, line))
    return np.array(points).reshape(-1, 2)


def strands(values, gap):
    """The groups of the sorted values split where neighbours are more than gap apart."""
    ordered = np.sort(values)
    cuts = np.nonzero(np.diff(ordered) > gap)[0] + 1
    return np.split(ordered, cuts)


def wing_tortuosity(u, v, bins):
    """The polyline through the main strand's mean v of each occupied bin, over the span."""
    centres, offsets = [], []
    for lower, members in bins:
        main = max(members, key=len)
        centres.append(lower)
        offsets.append(main.mean())
    if len(centres) < 2:
        return None
    centres, offsets = np.array(centres), np.array(offsets)
    order = np.argsort(centres)
    du, dv = np.diff(centres[order]), np.diff(offsets[order])
    span = centres[order][-1] - centres[order][0]
    return float(np.sum(np.hypot(du, dv)) / span) if span > 0 else None


def fracture_shape(run_dir, bin_mm, gap_mm):
    summary = read_json(os.path.join(run_dir, "summary.json"))
    azimuth = summary.get("fracture_azimuth_deg")
    if azimuth is None:
        raise InputError("{}/summary.json: no fracture_azimuth_deg".format(run_dir))
    cx, cy = specimen_centre(summary, run_dir)
    points = injection_cracks(run_dir, summary.get("fluid_at_boundary_step"))
    if len(points) < 2:
        raise InputError("{}/cracks.csv: fewer than two cracks of the injection".format(run_dir))
    angle = math.radians(azimuth)
    along = np.array([math.cos(angle), math.sin(angle)])
    across = np.array([-along[1], along[0]])
    relative = points - [cx, cy]
    u, v = relative @ along, relative @ across
    occupied, branched, counts, wings = 0, 0, [], []
    for side in (1.0, -1.0):
        wing_u, wing_v = side * u[side * u >= 0], v[side * u >= 0]
        bins = []
        if len(wing_u):
            index = np.floor(wing_u / bin_mm).astype(int)
            for b in np.unique(index):
                members = strands(wing_v[index == b], gap_mm)
                bins.append((b * bin_mm, members))
                counts.append(len(members))
                occupied += 1
                branched += len(members) >= 2
        wings.append(wing_tortuosity(wing_u, wing_v, bins))
    tortuosity = [w for w in wings if w is not None]
    return {
        "run": os.path.basename(os.path.normpath(run_dir)),
        "cracks": len(points),
        "strands_per_bin": float(np.mean(counts)),
        "branched_bins_percent": 100.0 * branched / occupied,
        "rms_offset_mm": float(np.sqrt(np.mean(v * v))),
        "tortuosity": float(np.mean(tortuosity)) if tortuosity else None,
    }


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bin-mm", type=float, default=5.0)
    parser.add_argument("--gap-mm", type=float, default=5.0)
    parser.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    args = parser.parse_args(argv)
    if args.bin_mm <= 0 or args.gap_mm <= 0:
        parser.error("--bin-mm and --gap-mm must be positive")
    print("| run | cracks | strands per bin | branched bins (%) | rms offset (mm) | tortuosity |")
    print("|---|---:|---:|---:|---:|---:|")
    try:
        for run_dir in args.run_dirs:
            s = fracture_shape(run_dir, args.bin_mm, args.gap_mm)
            tortuosity = "-" if s["tortuosity"] is None else "{:.3f}".format(s["tortuosity"])
            print("| {} | {} | {:.2f} | {:.0f} | {:.2f} | {} |".format(
                s["run"], s["cracks"], s["strands_per_bin"], s["branched_bins_percent"],
                s["rms_offset_mm"], tortuosity))
    except InputError as error:
        print("fracture-shape.py: {}".format(error), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
