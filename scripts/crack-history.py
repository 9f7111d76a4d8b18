#!/usr/bin/python3
"""The growth of the fracture in runs of one case side by side (docs/sensitivity.md).

    scripts/crack-history.py RUN_DIR... [--times T1,T2,...] [--names A,B,...]

For each time since the start of injection (seconds; default: ten times spread over
the shortest run's injection) prints, per run, the borehole pressure (the last
timeseries.csv row at or before it; '-' where the folder has none), the cracks formed by then (tensile + shear, from
cracks.csv, those before injection excluded) and the sum of their widths: the check
that two runs which differ in a numerical choice (density scaling, the time step) grow
the same fracture at the same time, not only reach the same end. A run still going (no
summary.json yet) is read from what it has written; a run without cracks.csv yet
prints '-' for its cracks.
"""

import argparse
import bisect
import csv
import json
import pathlib
import sys


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class Run:
    def __init__(self, directory, name):
        self.name = name
        directory = pathlib.Path(directory)
        series = directory / "timeseries.csv"
        cracks = directory / "cracks.csv"
        if not series.is_file() and not cracks.is_file():
            sys.exit(f"{directory}: no timeseries.csv or cracks.csv (expected a hydrofrac "
                     "run's output folder)")
        rows = read_rows(series) if series.is_file() else []
        rows = [r for r in rows if float(r["time_since_injection_s"]) >= 0.0]
        self.series_times = [float(r["time_since_injection_s"]) for r in rows]
        self.pressures = [float(r["borehole_pressure_mpa"]) for r in rows]
        self.cracks = None
        self.simulated_end = None
        summary = directory / "summary.json"
        if summary.is_file():
            s = json.loads(summary.read_text())
            if s.get("simulated_time_s") is not None and s.get("injection_start_time_s") is not None:
                self.simulated_end = s["simulated_time_s"] - s["injection_start_time_s"]
        if cracks.is_file():
            self.cracks = sorted(
                (float(r["time_since_injection_s"]), r["mode"], float(r["length_mm"]))
                for r in read_rows(cracks)
                if float(r["time_since_injection_s"]) >= 0.0
            )

    def end(self):
        """The last time since injection the run's files cover."""
        if self.simulated_end is not None:
            return self.simulated_end
        return self.series_times[-1] if self.series_times else 0.0

    def pressure_at(self, t):
        if not self.series_times:  # timeseries.csv not kept (a committed copy over 1 MB)
            return None
        k = bisect.bisect_right(self.series_times, t) - 1
        return self.pressures[k] if k >= 0 else None

    def cracks_by(self, t):
        if self.cracks is None or t > self.end():
            return None
        done = [c for c in self.cracks if c[0] <= t]
        tensile = sum(1 for c in done if c[1] == "tensile")
        return tensile, len(done) - tensile, sum(c[2] for c in done)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="hydrofrac output folders")
    parser.add_argument("--times", help="times since injection, s, comma-separated")
    parser.add_argument("--names", help="column names, comma-separated (default: folder names)")
    args = parser.parse_args()
    names = args.names.split(",") if args.names else [pathlib.Path(r).name for r in args.runs]
    if len(names) != len(args.runs):
        sys.exit(f"--names: got {len(names)} names for {len(args.runs)} runs")
    runs = [Run(d, n) for d, n in zip(args.runs, names)]
    if args.times:
        try:
            times = [float(t) for t in args.times.split(",")]
        except ValueError:
            sys.exit(f"--times: got '{args.times}', expected numbers (s) separated by commas")
    else:
        last = min(r.end() for r in runs)
        times = [last * (k + 1) / 10 for k in range(10)]
    header = ["time since injection (s)"]
    for r in runs:
        header += [f"{r.name}: P (MPa)", f"{r.name}: cracks T + S", f"{r.name}: length (mm)"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---:|" * len(header))
    for t in times:
        cells = [f"{t:.4g}"]
        for r in runs:
            p = r.pressure_at(t) if t <= r.end() else None
            c = r.cracks_by(t)
            cells.append("-" if p is None else f"{p:.2f}")
            cells.append("-" if c is None else f"{c[0]} + {c[1]}")
            cells.append("-" if c is None else f"{c[2]:.1f}")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
