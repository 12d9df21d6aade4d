"""Runs the project's three FMUs in fmpy and prints what they gave, as JSON (for tests/test_portable_fmus.py).

usage: python fmpy_run.py PLANT.fmu CONTROLLER.fmu TRAJECTORY.fmu

Run by an interpreter of a virtual environment that holds fmpy and what pip installs with it, not
the project: it must not import anything of the project's.
"""

import json
import sys

from fmpy import simulate_fmu

plant, controller, trajectory = sys.argv[1:4]
omegas = ["omega1", "omega2", "omega3", "omega4"]
fall = simulate_fmu(plant, stop_time=1.0, output_interval=0.01, start_values={w: 0.0 for w in omegas},
                    output=["z", "zdot"])
command = simulate_fmu(controller, stop_time=1.0, output_interval=0.01, output=omegas)
reference = simulate_fmu(trajectory, stop_time=5.0, output_interval=0.01, output=["z_d"])
try:
    import scipy  # noqa: F401

    scipy_there = True
except ImportError:
    scipy_there = False
print(json.dumps({
    "python": sys.version.split()[0],
    "scipy": scipy_there,
    "z_1s": float(fall["z"][-1]),
    "zdot_1s": float(fall["zdot"][-1]),
    "omegas": [float(command[w][-1]) for w in omegas],
    "z_d_5s": float(reference["z_d"][-1]),
    "t_end": float(reference["time"][-1]),
}))
