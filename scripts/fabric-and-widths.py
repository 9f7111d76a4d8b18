#!/usr/bin/python3
"""The fabric of a run's specimen and where its cracks formed (docs/sensitivity.md).

    scripts/fabric-and-widths.py RUN_DIR [--bins N] [--specimen PACK_DIR]

Prints two Markdown tables from RUN_DIR/bonds.csv (every bond the specimen was made
with, intact or broken), particles.csv and cracks.csv:
- the histogram of the bond widths D (E2's 4 r_i r_j / (r_i + r_j), bonds.csv
  width_mm) against that of the cracks' widths (cracks.csv length_mm, the width of
  the bond that broke): whether fracture picks the narrow bonds;
- the coordination number (bonds per particle) by particle radius, with the share of
  particles bonded to fewer than three others (the fill rule of the source asks for
  at least three contacts).
With --specimen PACK_DIR (`hfdem pack CASE --out PACK_DIR` of the run's case: the same
specimen, particles in the same order, at their packed positions) it adds the same
figures for the interior particles alone, those farther than r_min / 2 from the
outline's bounding box (the edge chains, which rest on a wall, are left out).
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
    parser.add_argument("--specimen", type=pathlib.Path)
    args = parser.parse_args()
    bonds = read_rows(args.run / "bonds.csv")
    particles = read_rows(args.run / "particles.csv")
    cracks_file = args.run / "cracks.csv"
    cracks = read_rows(cracks_file) if cracks_file.exists() else []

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
          f"{100.0 * sum(d < 3 for d in degree) / len(degree):.1f} % with fewer than 3.")
    if args.specimen:
        packed = read_rows(args.specimen / "particles.csv")
        if len(packed) != len(particles):
            raise SystemExit(f"{args.specimen} holds {len(packed)} particles, the run "
                             f"{len(particles)}: not the run's specimen")
        x = [float(p["x_mm"]) for p in packed]
        y = [float(p["y_mm"]) for p in packed]
        r = [float(p["radius_mm"]) for p in packed]
        margin = 0.5 * min(r)
        box = (min(a - b for a, b in zip(x, r)), max(a + b for a, b in zip(x, r)),
               min(a - b for a, b in zip(y, r)), max(a + b for a, b in zip(y, r)))
        inner = [d for d, a, b, c in zip(degree, x, y, r)
                 if a - c > box[0] + margin and a + c < box[1] - margin
                 and b - c > box[2] + margin and b + c < box[3] - margin]
        print(f"Interior particles (not touching the outline): {len(inner)}, mean "
              f"{sum(inner) / len(inner):.3f}; {100.0 * sum(d < 3 for d in inner) / len(inner):.1f}"
              f" % with fewer than 3; {100.0 * sum(d < 4 for d in inner) / len(inner):.1f} % "
              f"with fewer than 4.")
    print()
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
