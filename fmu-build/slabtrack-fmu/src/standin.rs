//! Temporary stand-in for the core API (`slabtrack::params`, `slabtrack::track`) with exactly the
//! agreed signatures, so the FMU can be built and tested before the physics crate lands. It is a
//! modal rail beam on a uniform Winkler bed with unilateral Hertz wheels — not the slab track.
//! Deleted when `src/track.rs` is merged.
#![allow(missing_docs, dead_code, clippy::needless_range_loop)]

pub mod params {
    use std::fmt;

    #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "lowercase")]
    pub enum Pattern {
        Contact,
        Gapped,
        Partial,
    }

    impl Pattern {
        pub const ALL: [Pattern; 3] = [Pattern::Contact, Pattern::Gapped, Pattern::Partial];
        pub fn as_str(self) -> &'static str {
            match self {
                Pattern::Contact => "contact",
                Pattern::Gapped => "gapped",
                Pattern::Partial => "partial",
            }
        }
    }

    impl std::str::FromStr for Pattern {
        type Err = String;
        fn from_str(s: &str) -> Result<Pattern, String> {
            Pattern::ALL
                .into_iter()
                .find(|p| p.as_str() == s)
                .ok_or_else(|| format!("unknown pattern {s}"))
        }
    }

    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum ParamKind {
        Real,
        Integer,
    }

    #[derive(Debug, Clone, Copy)]
    pub struct ParamSpec {
        pub name: &'static str,
        pub kind: ParamKind,
        pub unit: &'static str,
        pub description: &'static str,
        pub min: f64,
        pub max: f64,
        pub track: bool,
        pub vehicle: bool,
    }

    const fn real(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        min: f64,
        max: f64,
        track: bool,
        vehicle: bool,
    ) -> ParamSpec {
        ParamSpec {
            name,
            kind: ParamKind::Real,
            unit,
            description,
            min,
            max,
            track,
            vehicle,
        }
    }

    static SPECS: [ParamSpec; 14] = [
        real(
            "vehicle.speed",
            "m/s",
            "Train speed (default 300 km/h; paper validates at 292 km/h)",
            0.0,
            150.0,
            false,
            true,
        ),
        real(
            "vehicle.x0",
            "m",
            "Position of the leading wheel at t = 0 (default 22 m)",
            0.0,
            1000.0,
            false,
            true,
        ),
        ParamSpec {
            name: "vehicle.cars",
            kind: ParamKind::Integer,
            unit: "",
            description: "Number of cars (default 1)",
            min: 1.0,
            max: 16.0,
            track: false,
            vehicle: true,
        },
        real(
            "contact.kh",
            "N/m",
            "Linear Hertz stiffness K_H (default 1.2e9 N/m; Zhai)",
            1e6,
            1e11,
            true,
            true,
        ),
        real(
            "rail.EI",
            "N·m²",
            "Rail bending stiffness, CHN60 (default 6.625e6 N·m²; Zhai et al. 2004)",
            1e5,
            1e8,
            true,
            false,
        ),
        real(
            "rail.m",
            "kg/m",
            "Rail mass per length, CHN60 (default 60.64 kg/m; Zhai et al. 2004)",
            1.0,
            1000.0,
            true,
            false,
        ),
        real(
            "fastener.k",
            "N/m",
            "Fastener stiffness K_rs (default 4.0e7 N/m; SV 2020)",
            1e5,
            1e10,
            true,
            false,
        ),
        real(
            "fastener.c",
            "N·s/m",
            "Fastener damping C_rs (default 5.2e4 N·s/m; SV 2020)",
            0.0,
            1e7,
            true,
            false,
        ),
        real(
            "fastener.spacing",
            "m",
            "Fastener spacing (default 0.629 m)",
            0.1,
            2.0,
            true,
            false,
        ),
        real(
            "settlement.wavelength",
            "m",
            "Settlement wavelength L (default 5 m)",
            0.5,
            50.0,
            true,
            false,
        ),
        real(
            "settlement.depth",
            "m",
            "Settlement depth H, the maximum of the trough (default 15 mm)",
            0.0,
            0.2,
            true,
            false,
        ),
        real(
            "settlement.start",
            "m",
            "Start x_0 of the trough (default 57.5 m: centred at 60 m)",
            0.0,
            120.0,
            true,
            false,
        ),
        real(
            "numerics.dt",
            "s",
            "Newmark time step (default 1e-4 s)",
            1e-6,
            1e-2,
            true,
            true,
        ),
        real(
            "run.probe_x",
            "m",
            "Position of the probes (default 60 m)",
            0.0,
            120.768,
            true,
            false,
        ),
    ];

    const DEFAULTS: [f64; 14] = [
        300.0 / 3.6,
        22.0,
        1.0,
        1.2e9,
        6.625e6,
        60.64,
        4.0e7,
        5.2e4,
        0.629,
        5.0,
        0.015,
        57.5,
        1e-4,
        60.0,
    ];

    #[derive(Debug, Clone, PartialEq)]
    pub struct ParamError(pub String);
    impl fmt::Display for ParamError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(&self.0)
        }
    }
    impl std::error::Error for ParamError {}

    pub type ScenarioError = ParamError;

    #[derive(Debug, Clone, PartialEq)]
    pub struct Scenario {
        values: Vec<f64>,
        pattern: Pattern,
    }

    impl Default for Scenario {
        fn default() -> Scenario {
            Scenario {
                values: DEFAULTS.to_vec(),
                pattern: Pattern::Partial,
            }
        }
    }

    impl Scenario {
        pub fn specs() -> &'static [ParamSpec] {
            &SPECS
        }
        pub fn get(&self, index: usize) -> f64 {
            self.values[index]
        }
        pub fn set(&mut self, index: usize, value: f64) {
            self.values[index] = value;
        }
        pub fn pattern(&self) -> Pattern {
            self.pattern
        }
        pub fn set_pattern(&mut self, p: Pattern) {
            self.pattern = p;
        }
        pub fn validate(&self) -> Result<(), ParamError> {
            for (s, v) in SPECS.iter().zip(&self.values) {
                if !(v.is_finite() && *v >= s.min && *v <= s.max) {
                    return Err(ParamError(format!(
                        "{} = {v} {}: must be in [{}, {}]",
                        s.name, s.unit, s.min, s.max
                    )));
                }
            }
            let (start, length) = (self.values[11], self.values[9]);
            if start + length > 120.768 {
                return Err(ParamError(format!(
                    "settlement.start + settlement.wavelength = {} m: must be ≤ 120.768 (the track)",
                    start + length
                )));
            }
            Ok(())
        }
        pub fn from_toml_str(s: &str) -> Result<Scenario, ScenarioError> {
            let mut sc = Scenario::default();
            for line in s
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
            {
                let (k, v) = line
                    .split_once('=')
                    .ok_or_else(|| ParamError(format!("bad line {line}")))?;
                let (k, v) = (k.trim().trim_matches('"'), v.trim().trim_matches('"'));
                if k == "settlement.pattern" {
                    sc.pattern = v.parse().map_err(ParamError)?;
                } else {
                    let i = SPECS
                        .iter()
                        .position(|s| s.name == k)
                        .ok_or_else(|| ParamError(format!("unknown {k}")))?;
                    sc.values[i] = v
                        .parse()
                        .map_err(|_| ParamError(format!("bad value {v}")))?;
                }
            }
            Ok(sc)
        }
        pub fn to_toml_string(&self) -> String {
            let mut s = format!("\"settlement.pattern\" = \"{}\"\n", self.pattern.as_str());
            for (spec, v) in SPECS.iter().zip(&self.values) {
                s.push_str(&format!("\"{}\" = {v:?}\n", spec.name));
            }
            s
        }
    }
}

pub mod track {
    use super::params::{Pattern, Scenario};
    use std::fmt;

    const LENGTH: f64 = 120.768;
    const MODES: usize = 40;
    const G: f64 = 9.81;

    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct WheelInput {
        pub x: f64,
        pub z: f64,
        pub vz: f64,
    }

    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct StepInfo {
        pub iterations: u32,
        pub residual: f64,
        pub contact_points: usize,
        pub substeps: u32,
    }

    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct Probe {
        pub z: f64,
        pub v: f64,
        pub a: f64,
    }

    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct TrackOutputs {
        pub contact_ratio: f64,
        pub support_force: f64,
        pub max_gap: f64,
        pub rail: Probe,
        pub slab: Probe,
        pub base: Probe,
    }

    #[derive(Debug)]
    pub struct ModelError(pub String);
    impl fmt::Display for ModelError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(&self.0)
        }
    }
    impl std::error::Error for ModelError {}

    #[derive(Debug)]
    pub enum SolveError {
        ContactNotConverged { iterations: u32, residual: f64 },
    }
    impl fmt::Display for SolveError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            let SolveError::ContactNotConverged {
                iterations,
                residual,
            } = self;
            write!(
                f,
                "contact iteration not converged after {iterations} iterations (residual {residual:e} m)"
            )
        }
    }
    impl std::error::Error for SolveError {}

    #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    pub struct TrackState {
        time: f64,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
    }

    pub struct TrackSim {
        n_wheels: usize,
        kh: f64,
        dt: f64,
        omega2: Vec<f64>,
        damping: Vec<f64>,
        gravity: Vec<f64>,
        norm: f64,
        probe_x: f64,
        zone: (f64, f64),
        k_found: f64,
        pattern: Pattern,
        s: TrackState,
    }

    impl TrackSim {
        pub fn new(scenario: &Scenario, n_wheels: usize) -> Result<TrackSim, ModelError> {
            scenario.validate().map_err(|e| ModelError(e.to_string()))?;
            let at = |name: &str| {
                let i = Scenario::specs()
                    .iter()
                    .position(|s| s.name == name)
                    .expect("known parameter");
                scenario.get(i)
            };
            let (ei, m) = (at("rail.EI"), at("rail.m"));
            let k_found = at("fastener.k") / at("fastener.spacing");
            let c_found = at("fastener.c") / at("fastener.spacing");
            let norm = (2.0 / (m * LENGTH)).sqrt();
            let mut omega2 = Vec::new();
            let mut damping = Vec::new();
            let mut gravity = Vec::new();
            for n in 1..=MODES {
                let kn = n as f64 * std::f64::consts::PI / LENGTH;
                omega2.push(ei * kn.powi(4) / m + k_found / m);
                damping.push(c_found / m);
                gravity.push(m * G * norm * (1.0 - (n as f64 * std::f64::consts::PI).cos()) / kn);
            }
            let start = at("settlement.start");
            Ok(TrackSim {
                n_wheels,
                kh: at("contact.kh"),
                dt: at("numerics.dt"),
                omega2,
                damping,
                gravity,
                norm,
                probe_x: at("run.probe_x"),
                zone: (start, start + at("settlement.wavelength")),
                k_found,
                pattern: scenario.pattern(),
                s: TrackState {
                    time: 0.0,
                    q: vec![0.0; MODES],
                    qd: vec![0.0; MODES],
                    qdd: vec![0.0; MODES],
                },
            })
        }

        pub fn time(&self) -> f64 {
            self.s.time
        }

        fn phi(&self, x: f64) -> [f64; MODES] {
            let mut p = [0.0; MODES];
            if (0.0..=LENGTH).contains(&x) {
                for (n, v) in p.iter_mut().enumerate() {
                    *v = self.norm * ((n + 1) as f64 * std::f64::consts::PI * x / LENGTH).sin();
                }
            }
            p
        }

        fn field(&self, x: f64, q: &[f64]) -> f64 {
            self.phi(x).iter().zip(q).map(|(p, q)| p * q).sum()
        }

        /// Solves (diag + K_H Σ_active φφᵀ) q = rhs + K_H Σ_active φ z with an active set.
        fn solve(
            &self,
            diag: &[f64],
            rhs: &[f64],
            wheels: &[(f64, f64)],
        ) -> Result<(Vec<f64>, StepInfo), SolveError> {
            let phis: Vec<[f64; MODES]> = wheels.iter().map(|w| self.phi(w.0)).collect();
            let mut active = vec![true; wheels.len()];
            for it in 1..=50u32 {
                let mut a = vec![0.0; MODES * MODES];
                let mut b = rhs.to_vec();
                for i in 0..MODES {
                    a[i * MODES + i] = diag[i];
                }
                for (j, w) in wheels.iter().enumerate().filter(|(j, _)| active[*j]) {
                    for r in 0..MODES {
                        b[r] += self.kh * phis[j][r] * w.1;
                        for c in 0..MODES {
                            a[r * MODES + c] += self.kh * phis[j][r] * phis[j][c];
                        }
                    }
                }
                let q = gauss(a, b);
                let now: Vec<bool> = wheels
                    .iter()
                    .zip(&phis)
                    .map(|(w, p)| w.1 - dot(p, &q) > 0.0)
                    .collect();
                if now == active {
                    let contact_points = active.iter().filter(|a| **a).count();
                    return Ok((
                        q,
                        StepInfo {
                            iterations: it,
                            residual: 0.0,
                            contact_points,
                            substeps: 1,
                        },
                    ));
                }
                active = now;
            }
            Err(SolveError::ContactNotConverged {
                iterations: 50,
                residual: f64::NAN,
            })
        }

        pub fn equilibrate(&mut self, wheels: &[WheelInput]) -> Result<StepInfo, SolveError> {
            assert_eq!(wheels.len(), self.n_wheels, "one input per wheel");
            let w: Vec<(f64, f64)> = wheels.iter().map(|w| (w.x, w.z)).collect();
            let (q, info) = self.solve(&self.omega2, &self.gravity, &w)?;
            self.s.q = q;
            self.s.qd.iter_mut().for_each(|v| *v = 0.0);
            self.s.qdd.iter_mut().for_each(|v| *v = 0.0);
            Ok(info)
        }

        pub fn advance(
            &mut self,
            wheels: &[WheelInput],
            vx: &[f64],
            h: f64,
        ) -> Result<StepInfo, SolveError> {
            assert_eq!(wheels.len(), self.n_wheels, "one input per wheel");
            assert_eq!(vx.len(), self.n_wheels, "one speed per wheel");
            let substeps = (h / self.dt).ceil().max(1.0) as u32;
            let dt = h / substeps as f64;
            let (a0, a1, a2) = (4.0 / (dt * dt), 2.0 / dt, 4.0 / dt);
            let diag: Vec<f64> = (0..MODES)
                .map(|i| self.omega2[i] + a0 + a1 * self.damping[i])
                .collect();
            let mut info = StepInfo {
                substeps,
                ..StepInfo::default()
            };
            for s in 1..=substeps {
                let tau = s as f64 * dt;
                let w: Vec<(f64, f64)> = wheels
                    .iter()
                    .zip(vx)
                    .map(|(w, v)| (w.x + v * tau, w.z + w.vz * tau))
                    .collect();
                let st = &self.s;
                let rhs: Vec<f64> = (0..MODES)
                    .map(|i| {
                        self.gravity[i]
                            + a0 * st.q[i]
                            + a2 * st.qd[i]
                            + st.qdd[i]
                            + self.damping[i] * (a1 * st.q[i] + st.qd[i])
                    })
                    .collect();
                let (q, si) = self.solve(&diag, &rhs, &w)?;
                for i in 0..MODES {
                    let qdd = a0 * (q[i] - self.s.q[i]) - a2 * self.s.qd[i] - self.s.qdd[i];
                    self.s.qd[i] += 0.5 * dt * (self.s.qdd[i] + qdd);
                    self.s.qdd[i] = qdd;
                    self.s.q[i] = q[i];
                }
                info.iterations = info.iterations.max(si.iterations);
                info.contact_points = si.contact_points;
            }
            self.s.time += h;
            Ok(info)
        }

        pub fn contact_force(&self, x: f64, z: f64) -> f64 {
            (self.kh * (z - self.rail_displacement(x))).max(0.0)
        }

        pub fn rail_displacement(&self, x: f64) -> f64 {
            self.field(x, &self.s.q)
        }

        pub fn outputs(&self) -> TrackOutputs {
            let p = self.probe_x;
            let rail = Probe {
                z: self.field(p, &self.s.q),
                v: self.field(p, &self.s.qd),
                a: self.field(p, &self.s.qdd),
            };
            let half = |r: Probe| Probe {
                z: 0.5 * r.z,
                v: 0.5 * r.v,
                a: 0.5 * r.a,
            };
            let n = 50;
            let support_force = (0..n)
                .map(|i| {
                    let x = self.zone.0 + (i as f64 + 0.5) * (self.zone.1 - self.zone.0) / n as f64;
                    self.k_found * self.field(x, &self.s.q) * (self.zone.1 - self.zone.0) / n as f64
                })
                .sum::<f64>();
            let ratio = if self.pattern == Pattern::Gapped {
                0.0
            } else {
                1.0
            };
            TrackOutputs {
                contact_ratio: ratio,
                support_force: support_force * ratio,
                max_gap: 0.0,
                rail,
                slab: half(rail),
                base: half(half(rail)),
            }
        }

        pub fn force_jacobian(
            &self,
            wheels: &[WheelInput],
            dfdz: &mut [f64],
            drail_dz: &mut [f64],
        ) {
            let n = self.n_wheels;
            assert_eq!(dfdz.len(), n * n, "n×n");
            assert_eq!(drail_dz.len(), n * n, "n×n");
            dfdz.iter_mut().for_each(|v| *v = 0.0);
            drail_dz.iter_mut().for_each(|v| *v = 0.0);
            for (k, w) in wheels.iter().enumerate() {
                if w.z - self.rail_displacement(w.x) > 0.0 {
                    dfdz[k * n + k] = self.kh;
                }
            }
        }

        pub fn state(&self) -> TrackState {
            self.s.clone()
        }

        pub fn restore(&mut self, state: &TrackState) -> Result<(), ModelError> {
            if state.q.len() != MODES {
                return Err(ModelError(format!(
                    "state has {} modes, expected {MODES}",
                    state.q.len()
                )));
            }
            self.s = state.clone();
            Ok(())
        }
    }

    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(a, b)| a * b).sum()
    }

    fn gauss(mut a: Vec<f64>, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        for k in 0..n {
            let p = (k..n)
                .max_by(|i, j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
                .expect("rows");
            if p != k {
                for c in 0..n {
                    a.swap(k * n + c, p * n + c);
                }
                b.swap(k, p);
            }
            for r in k + 1..n {
                let f = a[r * n + k] / a[k * n + k];
                for c in k..n {
                    a[r * n + c] -= f * a[k * n + c];
                }
                b[r] -= f * b[k];
            }
        }
        for k in (0..n).rev() {
            let s: f64 = (k + 1..n).map(|c| a[k * n + c] * b[c]).sum();
            b[k] = (b[k] - s) / a[k * n + k];
        }
        b
    }
}
