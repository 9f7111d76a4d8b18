#!/usr/bin/python3
"""The shape of the saturated zone before crack initiation (docs/results.md, claim 1).

    scripts/saturated-zone-shape.py RUN_DIR...

Reads RUN_DIR/snapshots/before_initiation_domains.vtp of each hydrofrac run (ascii or
binary, through python/hfdem_plot.py's reader) and prints, for the saturated rock
domains (saturation 1, not the borehole's cavity): their number and area, the extent of
their centroids along x and y, and the ratio of the area-weighted rms distances from
the borehole centre along x and along y (1 for a zone symmetric about the hole, > 1
for one elongated along x).
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import hfdem_plot  # noqa: E402

hfdem_plot.import_plotting()
np = hfdem_plot.np


def polygon_area(points, polygon):
    x, y = points[polygon, 0], points[polygon, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def zone_shape(run_dir):
    domains = hfdem_plot.read_vtp(os.path.join(run_dir, "snapshots", "before_initiation_domains.vtp"))
    points, polygons = domains["points"], domains["polygons"]
    saturation = np.asarray(domains["cell_data"]["saturation"])
    cavity = np.asarray(domains["cell_data"]["cavity"])
    centroids = np.array([points[p].mean(axis=0) for p in polygons])
    areas = np.array([polygon_area(points, p) for p in polygons])
    centre = centroids[cavity > 0].mean(axis=0)
    wet = (saturation >= 1.0) & (cavity == 0)
    name = os.path.basename(os.path.normpath(run_dir))
    if not wet.any():
        return "{}: no saturated rock domain before initiation".format(name)
    dx, dy = centroids[wet, 0] - centre[0], centroids[wet, 1] - centre[1]
    ratio = np.sqrt(np.sum(areas[wet] * dx * dx) / np.sum(areas[wet] * dy * dy))
    return ("{}: {} saturated rock domains, {:.0f} mm^2, centroids over {:.1f} mm along x "
            "and {:.1f} mm along y, rms x / rms y = {:.2f}").format(
                name, int(wet.sum()), areas[wet].sum() * 1e6, np.ptp(dx) * 1e3,
                np.ptp(dy) * 1e3, ratio)


def main(argv):
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    for run_dir in argv:
        print(zone_shape(run_dir))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
