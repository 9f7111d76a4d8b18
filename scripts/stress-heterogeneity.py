#!/usr/bin/python3
"""How heterogeneous the particle stresses are before injection (docs/results.md, claim 9).

    scripts/stress-heterogeneity.py [--inner A] [--outer MM] RUN_DIR...

Reads RUN_DIR/snapshots/before_injection_particles.vtp (the particle stresses of E21
after the confinement, through python/hfdem_plot.py's reader) and RUN_DIR/case.toml
(the resolved case: the confinement and the borehole; so a run still going can be
read once it is past its confinement), and prints per run, over the particles whose centre
lies between --inner hole radii (default 2) and --outer mm (default 85) from the
specimen's centre:

- the spread of the particles' mean stress p = (sigma_xx + sigma_yy) / 2 about Kirsch's
  solution for the hole (docs/stress-maps.md): rms(p - c p_K) / mean(c p_K), with c the
  least-squares factor between the two (the particle stresses of E21 are per solid area,
  so their mean exceeds the continuum stress by about 1 / (1 - porosity));
- the same for the deviatoric stress q = sqrt(((sigma_xx - sigma_yy) / 2)^2 + sigma_xy^2);
- the mean of p / (c p_K) in the four radius quartiles, smallest first: whether the
  small or the large particles carry the stress concentrations.

The particle stresses are not smoothed (no stress-map averaging radius, which is 4 r_max
and so differs between models), so the measure compares models of different radius
ranges on the same footing.
"""

import argparse
import os
import sys
import tomllib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import hfdem_plot  # noqa: E402

hfdem_plot.import_plotting()
np = hfdem_plot.np


def kirsch_cartesian(x, y, a, s_x, s_y):
    """Kirsch's stresses (compression positive) at (x, y) from the hole's centre: a
    traction-free hole of radius a under the far field (s_x, s_y)."""
    r2 = x * x + y * y
    theta = np.arctan2(y, x)
    q = (a * a) / r2
    mean, half = 0.5 * (s_x + s_y), 0.5 * (s_x - s_y)
    c2, s2 = np.cos(2 * theta), np.sin(2 * theta)
    s_r = mean * (1 - q) + half * (1 - 4 * q + 3 * q * q) * c2
    s_t = mean * (1 + q) - half * (1 + 3 * q * q) * c2
    t_rt = -half * (1 + 2 * q - 3 * q * q) * s2
    c, s = np.cos(theta), np.sin(theta)
    s_xx = s_r * c * c + s_t * s * s - 2 * t_rt * s * c
    s_yy = s_r * s * s + s_t * c * c + 2 * t_rt * s * c
    s_xy = (s_r - s_t) * s * c + t_rt * (c * c - s * s)
    return s_xx, s_yy, s_xy


def scaled_spread(values, reference):
    """rms(values - c reference) / mean(c reference), c the least-squares factor; and c."""
    c = np.dot(values, reference) / np.dot(reference, reference)
    return np.sqrt(np.mean((values - c * reference) ** 2)) / np.mean(c * reference), c


def heterogeneity(run_dir, inner_radii, outer_mm):
    with open(os.path.join(run_dir, "case.toml"), "rb") as f:
        case = tomllib.load(f)
    a = 0.5e-3 * case["specimen"]["borehole_diameter_mm"]
    s_x = 1e6 * case["confinement"]["stress_x_mpa"]
    s_y = 1e6 * case["confinement"]["stress_y_mpa"]
    vtp = hfdem_plot.read_vtp(os.path.join(run_dir, "snapshots", "before_injection_particles.vtp"))
    points = vtp["points"]
    radius = np.asarray(vtp["point_data"]["radius_m"])
    stress = np.asarray(vtp["point_data"]["stress_xx_yy_xy_pa"]).reshape(-1, 3)
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    dx, dy = points[:, 0] - centre[0], points[:, 1] - centre[1]
    distance = np.hypot(dx, dy)
    keep = (distance >= inner_radii * a) & (distance <= 1e-3 * outer_mm)
    k_xx, k_yy, k_xy = kirsch_cartesian(dx[keep], dy[keep], a, s_x, s_y)
    p = 0.5 * (stress[keep, 0] + stress[keep, 1])
    q = np.hypot(0.5 * (stress[keep, 0] - stress[keep, 1]), stress[keep, 2])
    p_spread, c = scaled_spread(p, 0.5 * (k_xx + k_yy))
    q_spread, _ = scaled_spread(q, np.hypot(0.5 * (k_xx - k_yy), k_xy))
    r = radius[keep]
    ratio = p / (c * 0.5 * (k_xx + k_yy))
    edges = np.quantile(r, [0.25, 0.5, 0.75])
    quartile = np.searchsorted(edges, r, side="right")
    by_size = [ratio[quartile == k].mean() for k in range(4)]
    name = os.path.basename(os.path.normpath(run_dir))
    return ("{}: {} particles, r {:.2f}-{:.2f} mm; spread of p about Kirsch {:.3f}, of q {:.3f} "
            "(c = {:.3f}); p / (c p_K) by radius quartile {}").format(
                name, int(keep.sum()), 1e3 * r.min(), 1e3 * r.max(), p_spread, q_spread, c,
                " ".join("{:.3f}".format(v) for v in by_size))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--inner", type=float, default=2.0,
                        help="inner bound, in hole radii from the centre (default 2)")
    parser.add_argument("--outer", type=float, default=85.0,
                        help="outer bound, mm from the centre (default 85)")
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR")
    args = parser.parse_args(argv)
    for run_dir in args.runs:
        print(heterogeneity(run_dir, args.inner, args.outer))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
