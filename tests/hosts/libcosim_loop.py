"""Fly the closed loop of the three FMUs in the libcosim engine (libcosimpy) and print a JSON summary.

Usage: python libcosim_loop.py FMU_DIR STOP_S STEP_S

Run in its own process by the tests: libcosim aborts its host process on an FMU error.
"""

import json
import sys

from libcosimpy.CosimEnums import CosimExecutionState
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

STATES = ("x", "y", "z", "phi", "theta", "psi", "xdot", "ydot", "zdot", "phidot", "thetadot", "psidot")
REFERENCE = ("x_d", "xdot_d", "xddot_d", "y_d", "ydot_d", "yddot_d", "z_d", "zdot_d", "zddot_d",
             "psi_d", "psidot_d", "psiddot_d")


def main(fmu_dir: str, stop: float, step: float) -> None:
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=round(step * 1e9))
    idx = {n: ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=f"{fmu_dir}/{n}.fmu", instance_name=n))
           for n in ("plant", "controller", "trajectory", "wind")}
    refs = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}

    def connect(src, dst, names, dst_names=None):
        for a, b in zip(names, dst_names or names, strict=True):
            ex.connect_real_variables(idx[src], refs[src][a], idx[dst], refs[dst][b])

    connect("trajectory", "controller", REFERENCE)
    connect("plant", "controller", STATES)
    connect("controller", "plant", [f"omega{k}" for k in range(1, 5)])
    connect("wind", "plant", ["w_x", "w_y", "w_z"])  # still air, as the default system
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    ok = ex.simulate_until(target_time=round(stop * 1e9))
    status = ex.status()
    errors = observer.last_real_values(idx["controller"], [refs["controller"][f"e_{a}"] for a in "xyz"])
    position = observer.last_real_values(idx["plant"], [refs["plant"][a] for a in "xyz"])
    print(json.dumps({"ok": bool(ok), "time": status.current_time / 1e9,
                      "stopped": status.state == CosimExecutionState.STOPPED.value or ok,
                      "errors": errors, "position": position, "variables": {n: len(r) for n, r in refs.items()}}))


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))
