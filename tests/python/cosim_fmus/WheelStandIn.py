"""A vehicle stand-in for SlabTrack (FMI 2 CS through pythonfmu): four unsprung masses.

Wheel k has mass m and a constant downward preload P (its share of the car's weight, no
suspension): m z_k'' = P − F_k, z positive downward, F the contact force (compression positive).
It runs at constant speed: x_k = x0_k + v t. The input force is held over a communication step
and the motion integrated exactly for it. In Initialization Mode the wheels are seated on the
input rail displacement: z_k = rail_z_k + P / K_H (the Hertz spring carries exactly P), at rest;
a master that solves the coupled initial values then starts from the static equilibrium.
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

WHEELS = 4


class WheelStandIn(Fmi2Slave):
    author = "slabtrack"
    description = "Four unsprung masses with a constant preload, for coupling tests"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.m = 900.0
        self.P = 76027.5
        self.K_H = 1.2e9
        self.speed = 300.0 / 3.6
        self.x0 = [22.0, 19.5, 4.625, 2.125]
        self.F = [0.0] * WHEELS
        self.rail_z = [0.0] * WHEELS
        self.z = [0.0] * WHEELS
        self.vz = [0.0] * WHEELS
        self.t = 0.0
        self.initializing = False
        for name in ("m", "P", "K_H", "speed"):
            self.register_variable(
                Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
            )
        for k in range(WHEELS):
            self._register_wheel(k)

    def _register_wheel(self, k):
        w = f"wheel[{k + 1}]"
        fixed = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        self.register_variable(Real(f"{w}.x0", getter=lambda: self.x0[k],
                                    setter=lambda v: self._put(self.x0, k, v), **fixed))
        self.register_variable(Real(f"{w}.F", causality=Fmi2Causality.input,
                                    getter=lambda: self.F[k],
                                    setter=lambda v: self._put(self.F, k, v)))
        self.register_variable(Real(f"{w}.rail_z", causality=Fmi2Causality.input,
                                    getter=lambda: self.rail_z[k],
                                    setter=lambda v: self._put(self.rail_z, k, v)))
        self.register_variable(Real(f"{w}.x", causality=Fmi2Causality.output,
                                    getter=lambda: self.x0[k] + self.speed * self.t))
        self.register_variable(Real(f"{w}.z", causality=Fmi2Causality.output,
                                    getter=lambda: self._z(k)))
        self.register_variable(Real(f"{w}.vz", causality=Fmi2Causality.output,
                                    getter=lambda: 0.0 if self.initializing else self.vz[k]))

    @staticmethod
    def _put(values, k, v):
        values[k] = v

    def _z(self, k):
        if self.initializing:
            return self.rail_z[k] + self.P / self.K_H
        return self.z[k]

    def enter_initialization_mode(self):
        self.initializing = True

    def exit_initialization_mode(self):
        self.z = [self._z(k) for k in range(WHEELS)]
        self.vz = [0.0] * WHEELS
        self.initializing = False

    def do_step(self, current_time, step_size):
        for k in range(WHEELS):
            a = (self.P - self.F[k]) / self.m
            self.z[k] += self.vz[k] * step_size + 0.5 * a * step_size * step_size
            self.vz[k] += a * step_size
        self.t = current_time + step_size
        return True
