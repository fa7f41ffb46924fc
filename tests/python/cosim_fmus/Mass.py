"""A point mass for the co-simulation master tests (FMI 2 CS through pythonfmu).

m x'' = m g + F, positive x downward. The input force is held constant over a communication step
and the motion integrated exactly for that constant force. With `seat = true` the mass starts at
rest at the input `x_seat` (set in Initialization Mode), which the spring computes from the
weight `W` this FMU outputs: the coupled static equilibrium is then found by the master.
Setting `fail_at` > 0 makes do_step log an error and fail from that time on.
"""

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status


class Mass(Fmi2Slave):
    author = "slabtrack"
    description = "Point mass under gravity and an input force"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.m = 1.0
        self.g = 0.0
        self.x0 = 0.0
        self.v0 = 0.0
        self.seat = False
        self.fail_at = 0.0
        self.F = 0.0
        self.x_seat = 0.0
        self.x = 0.0
        self.v = 0.0
        self.initializing = False
        for name, unit in (("m", "kg"), ("g", "m/s2"), ("x0", "m"), ("v0", "m/s"), ("fail_at", "s")):
            self.register_variable(
                Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
            )
        self.register_variable(
            Boolean("seat", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        )
        self.register_variable(Real("F", causality=Fmi2Causality.input))
        self.register_variable(Real("x_seat", causality=Fmi2Causality.input))
        self.register_variable(
            Real("x", causality=Fmi2Causality.output, getter=self._x, setter=self._set_x)
        )
        self.register_variable(
            Real("v", causality=Fmi2Causality.output, getter=self._v, setter=self._set_v)
        )
        self.register_variable(
            Real("W", causality=Fmi2Causality.output, getter=lambda: self.m * self.g)
        )

    def _x(self):
        if self.initializing:
            return self.x_seat if self.seat else self.x0
        return self.x

    def _v(self):
        if self.initializing:
            return 0.0 if self.seat else self.v0
        return self.v

    def _set_x(self, value):
        self.x = value

    def _set_v(self, value):
        self.v = value

    def enter_initialization_mode(self):
        self.initializing = True

    def exit_initialization_mode(self):
        self.x = self._x()
        self.v = self._v()
        self.initializing = False

    def do_step(self, current_time, step_size):
        if self.fail_at > 0.0 and current_time >= self.fail_at:
            self.log(f"mass left the test range at t = {current_time:.4f} s", Fmi2Status.error)
            return False
        a = self.g + self.F / self.m
        self.x += self.v * step_size + 0.5 * a * step_size * step_size
        self.v += a * step_size
        return True
