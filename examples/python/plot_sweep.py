#!/usr/bin/python3
"""Post-processing of a sweep (docs/python.md): the borehole pressure of every case on
one figure, and a rose diagram of the crack orientations of each.

    examples/python/plot_sweep.py [OUT]    # the folder of sweep_viscosity.py; writes
                                           # OUT/pressure_curves.png and OUT/crack_roses.png
"""

import pathlib
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy

import hfdem

out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path("out/sweep-viscosity")
runs = sorted(d for d in out.iterdir() if (d / "summary.json").exists() and d.name != "cases")
results = [hfdem.Result(d) for d in runs]

fig, ax = plt.subplots(figsize=(7, 4.5))
for r in results:
    t = r.timeseries
    ax.plot(1e3 * t["time_since_injection_s"], t["borehole_pressure_mpa"], label=r.out_dir.name)
ax.set_xlabel("time since injection started (ms)")
ax.set_ylabel("borehole pressure (MPa)")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(out / "pressure_curves.png", dpi=150)

fig, axes = plt.subplots(1, len(results), subplot_kw={"projection": "polar"},
                         figsize=(3.2 * len(results), 3.4), squeeze=False)
bins = numpy.linspace(0.0, numpy.pi, 19)
for ax, r in zip(axes[0], results):
    cracks = r.cracks
    angles = numpy.radians(cracks["orientation_deg"]) % numpy.pi if cracks is not None else []
    counts, _ = numpy.histogram(angles, bins=bins)
    # A crack line at angle a is also one at a + pi: the rose is symmetric.
    widths = numpy.diff(bins)
    ax.bar(bins[:-1], counts, width=widths, align="edge", color="tab:red", alpha=0.7)
    ax.bar(bins[:-1] + numpy.pi, counts, width=widths, align="edge", color="tab:red", alpha=0.7)
    ax.set_title(r.out_dir.name, fontsize=7)
    ax.set_yticklabels([])
fig.tight_layout()
fig.savefig(out / "crack_roses.png", dpi=150)
print(f"wrote {out / 'pressure_curves.png'} and {out / 'crack_roses.png'}")
