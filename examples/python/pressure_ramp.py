#!/usr/bin/python3
"""Custom loading through hfdem.Simulation: pump the borehole, then hold (docs/python.md).

    examples/python/pressure_ramp.py

The quickstart's specimen, built without its confinement (a free specimen): the fluid
on, the borehole pumped at the rate that would raise a sealed, rigid borehole's
pressure by R = 2000 MPa/s (Q = R V_b / K_f, as the hydrofrac scenario does) until its
pressure reaches 10 MPa, then the pump stopped and the pressure watched while the fluid
leaks into the rock. Prints the borehole pressure and the crack count as it goes.
"""

import pathlib

import hfdem

ROOT = pathlib.Path(__file__).resolve().parents[2]
case = hfdem.load_case(ROOT / "examples" / "quickstart.toml")
sim = hfdem.Simulation(case)
sim.enable_fluid()
bulk_modulus = case["fluid.bulk_modulus_gpa"] * 1e9
rate = 2000e6 * sim.borehole_volume_m3 / bulk_modulus  # m^3/s
sim.set_injection_rate(rate)
print(f"{len(sim.radii)} particles, dt = {sim.time_step_s:.3g} s, Q = {rate:.3g} m^3/s")

target = 10e6
while sim.borehole_pressure_pa < target and sim.time_s < 0.05:
    sim.step(500)
    print(f"pumping: t = {1e3 * sim.time_s:7.3f} ms, P = {sim.borehole_pressure_pa / 1e6:6.2f} MPa, "
          f"cracks {len(sim.cracks())}")
sim.set_injection_rate(0.0)
for _ in range(10):
    sim.step(1000)
    print(f"holding: t = {1e3 * sim.time_s:7.3f} ms, P = {sim.borehole_pressure_pa / 1e6:6.2f} MPa, "
          f"cracks {len(sim.cracks())}")
