"""A third-party vehicle for SlabTrackForce (FMI 2 CS through pythonfmu) that owns its contact.

Four unsprung masses m with a constant downward preload P (no suspension), z positive downward:
m z_k'' = P − F_k, each wheel pressing on the rail through its own Hertz contact,
F_k = ((z_k − r_k) / G)^(3/2) while the compression is positive and 0 otherwise (a wheel off
the rail carries nothing), G = 4.57 R^−0.149 × 1e−8 m/N^(2/3) (Zhai's conical profile,
R = 0.46 m). It runs at constant speed: x_k = x0_k + v t.

Inputs: the running surface's height r_k = `wheel[k].rail_z` and its velocity `wheel[k].rail_vz`
under each wheel (SlabTrackForce's outputs); outputs `wheel[k].x`, `wheel[k].F` (its own law at
the present z and rail_z: direct feedthrough from rail_z) and `wheel[k].z`. Inside a step the
rail is extrapolated, r(τ) = r + ṙ τ, and the wheels integrate with the contact in 20 substeps
(velocity Verlet; the contact's period, 2π √(m / k_t) ≈ 5.4 ms, spans hundreds of them). Until
the first step F = P; at the first step each wheel is seated on the rail it is given,
z = r + G P^(2/3), so the pair starts in static equilibrium whatever the importer exchanged.
"""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

WHEELS = 4
SUBSTEPS = 20


class HertzVehicle(Fmi2Slave):
    author = "slabtrack"
    description = "Four unsprung masses on their own Hertz contact, for force-coupling tests"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.m = 900.0
        self.P = 76027.5
        self.R = 0.46
        self.speed = 300.0 / 3.6
        self.x0 = [22.0, 19.5, 4.625, 2.125]
        self.rail_z = [0.0] * WHEELS
        self.rail_vz = [0.0] * WHEELS
        self.z = [0.0] * WHEELS
        self.vz = [0.0] * WHEELS
        self.t = 0.0
        self.started = False
        for name in ("m", "P", "R", "speed"):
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
        self.register_variable(Real(f"{w}.rail_z", causality=Fmi2Causality.input,
                                    getter=lambda: self.rail_z[k],
                                    setter=lambda v: self._put(self.rail_z, k, v)))
        self.register_variable(Real(f"{w}.rail_vz", causality=Fmi2Causality.input,
                                    getter=lambda: self.rail_vz[k],
                                    setter=lambda v: self._put(self.rail_vz, k, v)))
        self.register_variable(Real(f"{w}.x", causality=Fmi2Causality.output,
                                    getter=lambda: self.x0[k] + self.speed * self.t))
        self.register_variable(Real(f"{w}.F", causality=Fmi2Causality.output,
                                    getter=lambda: self._force(k)))
        self.register_variable(Real(f"{w}.z", causality=Fmi2Causality.output,
                                    getter=lambda: self.z[k]))

    @staticmethod
    def _put(values, k, v):
        values[k] = v

    def _g(self):
        return 4.57 * self.R ** -0.149 * 1e-8

    def _law(self, delta):
        return (delta / self._g()) ** 1.5 if delta > 0.0 else 0.0

    def _force(self, k):
        if not self.started:
            return self.P
        return self._law(self.z[k] - self.rail_z[k])

    # The whole state for a rollback (the iterative master saves and restores it every step):
    # pythonfmu's default keeps only what its variables' setters restore.
    _STATE = ("z", "vz", "rail_z", "rail_vz", "t", "started")

    def _get_fmu_state(self):
        return {name: getattr(self, name) for name in self._STATE}

    def _set_fmu_state(self, state):
        for name in self._STATE:
            value = state[name]
            setattr(self, name, list(value) if isinstance(value, list) else value)

    def do_step(self, current_time, step_size):
        if not self.started:
            compression = self._g() * self.P ** (2.0 / 3.0)
            self.z = [r + compression for r in self.rail_z]
            self.vz = [0.0] * WHEELS
            self.started = True
        dt = step_size / SUBSTEPS
        for k in range(WHEELS):
            z, v, r0, rv = self.z[k], self.vz[k], self.rail_z[k], self.rail_vz[k]
            a = (self.P - self._law(z - r0)) / self.m
            for i in range(1, SUBSTEPS + 1):
                v += 0.5 * dt * a
                z += dt * v
                a = (self.P - self._law(z - (r0 + rv * i * dt))) / self.m
                v += 0.5 * dt * a
            self.z[k], self.vz[k] = z, v
        self.t = current_time + step_size
        return True
