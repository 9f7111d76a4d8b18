"""What the Python test tiers (tests/python, tests/vtk) share: where the program and the
tree are (HFDEM_BINARY, HFDEM_SOURCE_DIR; by default this checkout's build/hfdem and
root) and their tiny hydrofrac case.
"""

import os
import pathlib

SOURCE = pathlib.Path(os.environ.get("HFDEM_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
PROGRAM = os.environ.get("HFDEM_BINARY", str(SOURCE / "build" / "hfdem"))


def tiny_hydrofrac(max_time_s=0.001):
    """24 x 24 mm, r 0.5-1.0 mm (about 250 particles), a 6 mm hole, model B
    micro-parameters, masses scaled by 100, R = 2e4 MPa/s, `max_time_s` of injection
    (breakdown at about 22 MPa within 4 ms): seconds."""
    return """scenario = "hydrofrac"
title = "tiny hydrofrac"
[specimen]
outline = "rectangle"
width_mm = 24.0
height_mm = 24.0
borehole_diameter_mm = 6.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = 1
[rock]
young_modulus_gpa = 84
stiffness_ratio = 0.7
tensile_strength_mpa = 21.0
shear_strength_mpa = 249.0
[time]
density_scaling = 100.0
[output]
interval_steps = 200
[fluid]
zero_load_aperture_m = 5.775e-7
[confinement]
stress_x_mpa = 10.0
stress_y_mpa = 5.0
ramp_steps = 3000
[injection]
pressurizing_rate_mpa_s = 20000.0
max_time_s = {}
""".format(repr(float(max_time_s)))
