#!/usr/bin/python3
"""A viscosity x pressurizing-rate study of the quickstart case (docs/python.md).

    examples/python/sweep_viscosity.py [OUT]        # default out/sweep-viscosity

Four runs of examples/quickstart.toml (two at a time, one thread each): the low and
the high viscosity of the reference cases, at the quickstart's rate and at half of it.
The same call again skips the finished runs. Prints the table: the varied inputs first,
then the initiation and breakdown pressures and the crack counts.
"""

import pathlib
import sys

import hfdem

ROOT = pathlib.Path(__file__).resolve().parents[2]
out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path("out/sweep-viscosity")

case = hfdem.load_case(ROOT / "examples" / "quickstart.toml")
rate = case["injection.pressurizing_rate_mpa_s"]
table = hfdem.sweep(case, {"fluid.viscosity_pa_s": [1e-4, 0.1],
                           "injection.pressurizing_rate_mpa_s": [rate, rate / 2]},
                    out=out, jobs=2)
rows = table.to_dict("records") if hasattr(table, "to_dict") else table
columns = ["fluid.viscosity_pa_s", "injection.pressurizing_rate_mpa_s",
           "initiation_pressure_mpa", "breakdown_pressure_mpa", "breakdown_confirmed",
           "cracks_tensile", "cracks_shear", "status"]
print(" | ".join(columns))
for row in rows:
    print(" | ".join(str(row.get(c, "")) for c in columns))
