"""A linear spring for the co-simulation master tests (FMI 2 CS through pythonfmu).

F = -k x (direct feedthrough from the input position), and x_eq = W / k, the position where the
spring carries an input weight W.
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Spring(Fmi2Slave):
    author = "slabtrack"
    description = "Linear spring with direct feedthrough"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k = 1.0
        self.x = 0.0
        self.W = 0.0
        self.register_variable(
            Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        )
        self.register_variable(Real("x", causality=Fmi2Causality.input))
        self.register_variable(Real("W", causality=Fmi2Causality.input))
        self.register_variable(
            Real("F", causality=Fmi2Causality.output, getter=lambda: -self.k * self.x)
        )
        self.register_variable(
            Real("x_eq", causality=Fmi2Causality.output, getter=lambda: self.W / self.k)
        )

    def do_step(self, current_time, step_size):
        return True
