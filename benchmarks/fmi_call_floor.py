"""What one FMI call into a pythonfmu FMU costs when the slave does nothing: the floor under (b).

Usage::

    python benchmarks/fmi_call_floor.py [--reps 25]

Builds a pythonfmu FMU whose ``do_step`` returns at once and whose ``get_real``/``set_real``
return a constant list or store nothing, loads it with the master's :class:`~cosim.fmi.FmuComponent`
and times ``fmi2DoStep`` and batched ``fmi2GetReal``/``fmi2SetReal`` of 1, 12, 24 and 30 values
through the same ports the master uses. Best of ``--reps`` blocks of 5000 calls (the machine is
noisy; the best block is the cost without interference). Not a test.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from pythonfmu.builder import FmuBuilder

from cosim.fmi import LogRouter, open_fmu

SLAVE = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Idle(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for i in range(30):
            self.register_variable(Real(f"u{i}", causality=Fmi2Causality.input, getter=lambda: 0.0,
                                        setter=lambda v: None))

    def do_step(self, current_time, step_size):
        return True

    def get_real(self, vrs):
        return [0.0] * len(vrs)

    def set_real(self, vrs, values):
        pass
'''


def best(call, reps: int, block: int = 5000) -> float:
    """Best per-call time [us] over ``reps`` blocks."""
    out = float("inf")
    for _ in range(reps):
        start = time.perf_counter()
        for _ in range(block):
            call()
        out = min(out, (time.perf_counter() - start) / block * 1e6)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=25)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "idle.py"
        script.write_text(SLAVE, encoding="utf-8")
        fmu = FmuBuilder.build_FMU(script, dest=tmp)
        comp = open_fmu("idle", Path(fmu))
        comp.instantiate(LogRouter())
        comp.setup(0.0, None)
        comp.exit_initialization()
        clock = [0]

        def step() -> None:
            comp.do_step(clock[0] * 1e-3, 1e-3)
            clock[0] += 1

        print(f"fmi2DoStep           {best(step, args.reps):6.2f} us")
        for n in (1, 12, 24, 30):
            names = [f"u{i}" for i in range(n)]
            get, put = comp.port(names, "Real", "get"), comp.port(names, "Real", "set")
            print(f"fmi2GetReal {n:2d} values {best(get.transfer, args.reps):6.2f} us   "
                  f"fmi2SetReal {n:2d} values {best(put.transfer, args.reps):6.2f} us")
        comp.close()


if __name__ == "__main__":
    main()
