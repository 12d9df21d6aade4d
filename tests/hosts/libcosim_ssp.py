"""Run an exported .ssp in the libcosim engine and print plant positions as JSON rows [t, x, y, z].

Usage: python libcosim_ssp.py SYSTEM.ssp STOP_S STEP_S SAMPLE_S

Run in its own process by the tests: libcosim aborts its host process on an FMU error.
"""

import json
import sys

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver


def main(ssp: str, stop: float, step: float, sample: float) -> None:
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(ssp_path=ssp, step_size=round(step * 1e9))
    plant = next(s.index for s in ex.slave_infos() if s.name.decode() == "plant")
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(plant)}
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    rows = []
    n = round(stop / sample)
    for k in range(1, n + 1):
        if not ex.simulate_until(target_time=round(k * sample * 1e9)):
            break
        rows.append([k * sample, *observer.last_real_values(plant, [refs[a] for a in ("x", "y", "z")])])
    print(json.dumps(rows))


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]))
