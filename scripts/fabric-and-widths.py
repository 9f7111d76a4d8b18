#!/usr/bin/python3
"""The fabric of a run's specimen and where its cracks formed (docs/sensitivity.md).

    scripts/fabric-and-widths.py RUN_DIR [--bins N]

Prints two Markdown tables from RUN_DIR/bonds.csv (every bond the specimen was made
with, intact or broken), particles.csv and cracks.csv:
- the histogram of the bond widths D (E2's 4 r_i r_j / (r_i + r_j), bonds.csv
  width_mm) against that of the cracks' widths (cracks.csv length_mm, the width of
  the bond that broke): whether fracture picks the narrow bonds;
- the coordination number (bonds per particle) by particle radius, with the share of
  particles bonded to fewer than three others (the fill rule of the source asks for
  at least three contacts).
"""

import argparse
import csv
import pathlib


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def histogram(values, edges):
    counts = [0] * (len(edges) - 1)
    for v in values:
        for k in range(len(edges) - 1):
            last = k == len(edges) - 2
            if edges[k] <= v < edges[k + 1] or (last and v == edges[-1]):
                counts[k] += 1
                break
    return counts


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=pathlib.Path)
    parser.add_argument("--bins", type=int, default=8)
    args = parser.parse_args()
    bonds = read_rows(args.run / "bonds.csv")
    particles = read_rows(args.run / "particles.csv")
    cracks = read_rows(args.run / "cracks.csv")

    bond_widths = [float(b["width_mm"]) for b in bonds]
    crack_widths = [float(c["length_mm"]) for c in cracks]
    top = max(bond_widths + crack_widths)
    edges = [top * k / args.bins for k in range(args.bins + 1)]
    hb, hc = histogram(bond_widths, edges), histogram(crack_widths, edges)
    print(f"Bond and crack widths of {args.run.name}: {len(bond_widths)} bonds (mean "
          f"{sum(bond_widths) / len(bond_widths):.3f} mm), {len(crack_widths)} cracks (mean "
          f"{sum(crack_widths) / max(1, len(crack_widths)):.3f} mm).\n")
    print("| width (mm) | bonds | bonds (%) | cracks | cracks (%) | cracks per bond (%) |")
    print("|---|---:|---:|---:|---:|---:|")
    for k in range(args.bins):
        share_b = 100.0 * hb[k] / len(bond_widths)
        share_c = 100.0 * hc[k] / max(1, len(crack_widths))
        per_bond = f"{100.0 * hc[k] / hb[k]:.2f}" if hb[k] else "-"
        print(f"| {edges[k]:.2f}-{edges[k + 1]:.2f} | {hb[k]} | {share_b:.1f} | {hc[k]} | "
              f"{share_c:.1f} | {per_bond} |")

    degree = [0] * len(particles)
    for b in bonds:
        degree[int(b["i"])] += 1
        degree[int(b["j"])] += 1
    radii = [float(p["radius_mm"]) for p in particles]
    lo, hi = min(radii), max(radii)
    bins = 5
    redges = [lo + (hi - lo) * k / bins for k in range(bins + 1)]
    print(f"\nCoordination number (bonds per particle) of {args.run.name}: mean "
          f"{sum(degree) / len(degree):.3f} over {len(degree)} particles; "
          f"{100.0 * sum(d < 3 for d in degree) / len(degree):.1f} % with fewer than 3.\n")
    print("| radius (mm) | particles | mean bonds | fewer than 3 (%) | none (%) |")
    print("|---|---:|---:|---:|---:|")
    for k in range(bins):
        members = [d for r, d in zip(radii, degree)
                   if redges[k] <= r < redges[k + 1] or (k == bins - 1 and r == hi)]
        if not members:
            continue
        n = len(members)
        print(f"| {redges[k]:.2f}-{redges[k + 1]:.2f} | {n} | {sum(members) / n:.2f} | "
              f"{100.0 * sum(d < 3 for d in members) / n:.1f} | "
              f"{100.0 * sum(d == 0 for d in members) / n:.1f} |")


if __name__ == "__main__":
    main()
