"""A pythonfmu test FMU whose do_step raises at t >= fail_at (built by the tests with pythonfmu)."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Raising(Fmi2Slave):
    """Outputs the time until fail_at, then raises inside do_step."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fail_at = 0.5
        self.y = 0.0
        self.register_variable(Real("fail_at", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= self.fail_at:
            raise RuntimeError(f"raised inside do_step at t = {current_time}")
        self.y = current_time + step_size
        return True
