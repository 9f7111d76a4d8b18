#!/usr/bin/python3
"""How far the fluid lags behind the fracture's tips (docs/results.md, claim 3).

    scripts/fluid-lag.py [--within MM] RUN_DIR...

Reads RUN_DIR/cracks.csv and RUN_DIR/summary.json of each hydrofrac run and prints, for
each side of the specimen's outline (the summary's specimen width and height, origin at
the lower left corner), the time after the start of injection of the first crack whose
centre lies within --within mm (default 5) of that side, and how long before the fluid
first reached the outline (the `fluid_at_boundary` milestone) it formed. A fluid that
follows the tips closely reaches the outline just after the first crack gets there; a
lagging one long after.
"""

import argparse
import csv
import json
import os
import sys
import tomllib

REPOSITORY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def specimen_size(summary, run_dir):
    """(width, height) in mm: from the summary's inputs, or (older summaries) from its
    case file, a path in the repository."""
    if "inputs" in summary:
        inputs = summary["inputs"]
        return inputs["specimen.width_mm"], inputs["specimen.height_mm"]
    case_file = os.path.join(REPOSITORY, summary.get("case_file", ""))
    if not os.path.isfile(case_file):
        sys.exit("fluid-lag: {}: the summary has no inputs and its case file {} is not "
                 "there".format(run_dir, case_file))
    with open(case_file, "rb") as f:
        specimen = tomllib.load(f).get("specimen", {})
    return specimen.get("width_mm", 200.0), specimen.get("height_mm", 200.0)


def side_times(rows, width, height, within):
    """First crack time (s since injection) near each side, None where no crack is."""
    tests = {
        "left": lambda x, y: x <= within,
        "right": lambda x, y: x >= width - within,
        "bottom": lambda x, y: y <= within,
        "top": lambda x, y: y >= height - within,
    }
    times = {}
    for side, near in tests.items():
        hits = [float(r["time_since_injection_s"]) for r in rows
                if near(float(r["x_mm"]), float(r["y_mm"]))]
        times[side] = min(hits) if hits else None
    return times


def lag(run_dir, within):
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    width, height = specimen_size(summary, run_dir)
    with open(os.path.join(run_dir, "cracks.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    arrival = summary.get("fluid_at_boundary_time_since_injection_s")
    name = os.path.basename(os.path.normpath(run_dir))
    if arrival is None:
        return "{}: the fluid never reached the outline".format(name)
    parts = []
    for side, t in side_times(rows, width, height, within).items():
        if t is not None:
            parts.append("{} {:.1f} ms ({:.1f} ms before the fluid)".format(
                side, 1e3 * t, 1e3 * (arrival - t)))
    return "{}: fluid at the outline {:.1f} ms after injection; first crack within {:g} mm of " \
           "the {}".format(name, 1e3 * arrival, within,
                           "; ".join(parts) if parts else "outline: none")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--within", type=float, default=5.0,
                        help="distance from a side, mm (default 5)")
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR")
    args = parser.parse_args(argv)
    for run_dir in args.runs:
        print(lag(run_dir, args.within))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
