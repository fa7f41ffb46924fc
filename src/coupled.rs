//! The monolithic solver: vehicle and track in one Newmark-β system.
//!
//! The run starts from the coupled static equilibrium under gravity at t = 0 (the vehicle
//! standing on the track, the zone under the pattern's contact rule) and ends when the trailing
//! wheel is `run.run_out` past the settlement zone. Every step records one row of outputs named
//! like the FMI variables and hands it to a sink the caller provides ([`Coupled::run_into`]: a
//! file writer, an in-memory table, nothing), with the [`Summary`] updated as the run goes, so a
//! run's memory does not grow with its length and a run that stops keeps what it computed.
//!
//! Besides the FMI variables a row has what the engineering assessment needs and only the whole
//! system knows: the stress at the base–subgrade interface under the probe (the Kelvin law
//! k_g (u_h − s) + c_g u̇_h over the base width, switched by the pattern inside the zone), its
//! peak over the zone's contact points (their forces over the base width and the length each
//! stands for), and the largest rail, slab and base displacements over those points.

use std::ops::ControlFlow;
use std::time::Instant;

use crate::excitation::irregularity::RailSurface;
use crate::outputs;
use crate::params::Scenario;
use crate::structure::{self, Envelope, StructureFields};
use crate::summary::{Figures, Summary};
use crate::system::System;
use crate::track_sim::ZoneFields;
use crate::vehicle::{DOF_PER_CAR, dof_per_car, wheel_dofs, wheel_value};

/// The roll car's carbody roll among a car's unknowns: the first after the vertical car's ten.
const CARBODY_ROLL_DOF: usize = DOF_PER_CAR;
use crate::{ModelError, SolveError, StepInfo};

/// Results of a run: a table with one row per recorded time and a summary.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Column names.
    pub columns: Vec<String>,
    /// Row-major values.
    pub data: Vec<f64>,
    /// Figures of the run.
    pub summary: Summary,
}

impl RunResult {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len() / self.columns.len()
    }

    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name)?;
        let n = self.columns.len();
        Some(self.data.iter().skip(j).step_by(n).copied().collect())
    }
}

/// Vehicle and track solved together.
pub struct Coupled {
    scenario: Scenario,
    system: System,
    x: Vec<f64>,
    /// Where the track's outputs are read.
    fields: ZoneFields,
    /// The structure's internal forces and the void.
    structure: StructureFields,
    structure_row: [f64; structure::COLUMNS],
    /// The structure's columns in the static state under gravity alone.
    at_rest: [f64; structure::COLUMNS],
    /// Whether every zone point bore on the settled surface at rest (`None` before a run).
    zone_bears_at_rest: Option<bool>,
    envelope: Option<Envelope>,
    central: Vec<usize>,
}

impl Coupled {
    /// Assembles the system of `scenario`.
    pub fn new(scenario: &Scenario) -> Result<Self, ModelError> {
        scenario.validate_passage()?;
        let nw = scenario.vehicle.n_wheels();
        let system = System::new(scenario, true, nw);
        let zone_x = system.zone_x();
        let nz = zone_x.len();
        // The central half of each of the zone's intervals.
        let halves: Vec<(f64, f64)> = scenario
            .settlement
            .intervals()
            .into_iter()
            .map(|(a, b)| (a + 0.25 * (b - a), a + 0.75 * (b - a)))
            .collect();
        let central = (0..nz)
            .filter(|&j| {
                halves
                    .iter()
                    .any(|&(lo, hi)| zone_x[j] >= lo && zone_x[j] <= hi)
            })
            .collect();
        let fields = ZoneFields::new(&system, scenario);
        let structure = StructureFields::new(&system, scenario);
        let envelope = Envelope::new(&structure, &system);
        Ok(Self {
            scenario: scenario.clone(),
            system,
            x: vec![0.0; nw],
            fields,
            structure,
            structure_row: [0.0; structure::COLUMNS],
            at_rest: [f64::NAN; structure::COLUMNS],
            zone_bears_at_rest: None,
            envelope,
            central,
        })
    }

    /// The rail's running surface of the passage, its lead-in placed where the leading wheel
    /// starts.
    pub fn rail_surface(&self) -> RailSurface {
        let mut surface = self.system.surface().clone();
        surface.start_at(Some(self.scenario.vehicle.x0));
        surface
    }

    fn wheel_positions(&mut self, t: f64) {
        let v = &self.scenario.vehicle;
        for (k, x) in self.x.iter_mut().enumerate() {
            *x = v.x0 + v.speed * t - v.wheel_offset(k);
        }
    }

    /// The coupled static equilibrium at t = 0, in steady motion at the running speed
    /// ([`System::start_moving`]), with the step's effective matrix factored
    /// ([`System::prepare`]): the first step costs what any other does.
    pub fn equilibrate(&mut self) -> Result<StepInfo, SolveError> {
        self.wheel_positions(0.0);
        self.system.state_mut().time = 0.0;
        let speed = self.scenario.vehicle.speed;
        let info = self.system.start_moving(&self.x, None, speed)?;
        self.system.prepare(self.scenario.numerics.dt)?;
        Ok(info)
    }

    /// One time step of Δt.
    pub fn step(&mut self) -> Result<StepInfo, SolveError> {
        let dt = self.scenario.numerics.dt;
        let t = self.system.state().time + dt;
        self.wheel_positions(t);
        self.system.step(dt, &self.x, None)
    }

    /// Column names of [`Coupled::run`]'s table ([`outputs::passage_columns`]).
    pub fn columns(&self) -> Vec<String> {
        let cars = self.scenario.vehicle.cars;
        let mut c = outputs::passage_columns(self.x.len(), cars);
        if let System::TwoRail(_) = &self.system {
            c.extend(outputs::two_rail_columns(self.x.len() / 2, cars));
        }
        c
    }

    fn record(&mut self, info: &StepInfo, row: &mut Vec<f64>) {
        let s = self.system.state();
        let v = &self.scenario.vehicle;
        row.push(s.time);
        for k in 0..self.x.len() {
            let d = wheel_dofs(v, k);
            row.extend_from_slice(&[
                self.x[k],
                wheel_value(d, |i| s.q[i]),
                wheel_value(d, |i| s.v[i]),
                s.wheel_force[k],
                self.system.wheel_rail_displacement(k, self.x[k]),
            ]);
        }
        // The roll car's first ten unknowns per car are the vertical car's.
        let per_car = dof_per_car(v);
        for car in 0..v.cars {
            let o = car * per_car;
            row.extend_from_slice(&[s.q[o], s.a[o], s.q[o + 1]]);
        }
        for car in 0..v.cars {
            let o = car * per_car;
            row.extend_from_slice(&[s.q[o + 2], s.a[o + 2], s.q[o + 4], s.a[o + 4]]);
        }
        let out = self.fields.outputs(&self.system);
        for p in [out.rail, out.slab, out.base] {
            row.extend_from_slice(&[p.z, p.v, p.a]);
        }
        row.extend_from_slice(&[
            out.contact_ratio,
            out.support_force,
            out.max_gap,
            info.iterations as f64,
            info.residual,
            out.subgrade_stress_probe,
            out.subgrade_stress_max,
            out.rail_z_max,
            out.slab_z_max,
            out.base_z_max,
        ]);
        self.structure
            .update(&self.system, &self.x, &mut self.structure_row);
        row.extend_from_slice(&self.structure_row);
        if let Some(e) = &mut self.envelope {
            e.push(&self.structure);
        }
        if let System::TwoRail(t) = &self.system {
            // Each wheelset's two wheels stand at one x (its left wheel's).
            for k in (0..self.x.len()).step_by(2) {
                row.extend_from_slice(&[t.slab_roll(self.x[k]), t.base_roll(self.x[k])]);
            }
            let s = self.system.state();
            for car in 0..v.cars {
                row.push(s.q[car * per_car + CARBODY_ROLL_DOF]);
            }
        }
    }

    /// Runs the passage from the static equilibrium into an in-memory table; `progress` is told
    /// the share done. (The whole table is kept: for tests and short runs.)
    pub fn run(&mut self, progress: impl FnMut(f64)) -> Result<RunResult, SolveError> {
        let columns = self.columns();
        let mut data = Vec::new();
        let mut summary = Summary::default();
        self.run_into(
            &mut summary,
            |row| {
                data.extend_from_slice(row);
                ControlFlow::Continue(())
            },
            progress,
        )?;
        Ok(RunResult {
            columns,
            data,
            summary,
        })
    }

    /// Runs the passage from the static equilibrium, handing each row (the values of
    /// [`Coupled::columns`]) to `sink` as it is computed: the static start, then one row per
    /// step. `summary` is updated after every row, so on an error or when `sink` returns
    /// `Break` (the run then ends after that row) it holds the figures of the rows so far;
    /// `summary.steps` counts the steps taken. Nothing here allocates per step.
    pub fn run_into(
        &mut self,
        summary: &mut Summary,
        mut sink: impl FnMut(&[f64]) -> ControlFlow<()>,
        mut progress: impl FnMut(f64),
    ) -> Result<(), SolveError> {
        let columns = self.columns();
        let ncols = columns.len();
        let dt = self.scenario.numerics.dt;
        let steps = self.scenario.passage_steps() as usize;
        let mut figures = Figures::new(&columns);
        *summary = Summary {
            pattern: self.scenario.settlement.pattern.to_string(),
            static_wheel_load_n: self.scenario.vehicle.static_wheel_load(),
            ..Summary::default()
        };
        // The settled track at rest before the train arrives, on a system of its own.
        let rest = StructureFields::at_rest(&self.scenario)?;
        self.at_rest = rest.row;
        self.zone_bears_at_rest = Some(rest.zone_bears);
        figures.set_static(&self.at_rest);
        if let Some(e) = &mut self.envelope {
            e.push_static(&rest.fields);
        }
        drop(rest);
        figures.fill(summary);
        let static_info = self.equilibrate()?;
        let start = Instant::now();
        let mut touched = vec![false; self.central.len()];
        let mut touched_count = 0usize;
        let mut row = Vec::with_capacity(ncols);
        for i in 0..=steps {
            let info = if i == 0 {
                static_info
            } else {
                self.step().map_err(|cause| SolveError::InStep {
                    step: i,
                    time: i as f64 * dt,
                    cause: Box::new(cause),
                })?
            };
            row.clear();
            self.record(&info, &mut row);
            figures.push(&row);
            figures.fill(summary);
            let st = self.system.state();
            for (t, &j) in touched.iter_mut().zip(&self.central) {
                if !*t && st.zone_active[j] {
                    *t = true;
                    touched_count += 1;
                }
            }
            if i > 0 {
                summary.contact_fallback_steps += info.fallbacks;
            }
            summary.zone_centre_touched = if touched.is_empty() {
                0.0
            } else {
                touched_count as f64 / touched.len() as f64
            };
            summary.wall_s = start.elapsed().as_secs_f64();
            summary.realtime_factor = summary.simulated_s / summary.wall_s.max(1e-12);
            if sink(&row).is_break() {
                break;
            }
            if i % 256 == 0 {
                progress(i as f64 / steps.max(1) as f64);
            }
        }
        progress(1.0);
        Ok(())
    }

    /// The system (for inspection in tests).
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The structure's state of the last recorded row.
    pub fn structure(&self) -> &StructureFields {
        &self.structure
    }

    /// The structure's columns ([`crate::outputs::STRUCTURE`]) of the settled track at rest
    /// under gravity alone, before the train arrives (NaN before a run).
    pub fn at_rest(&self) -> &[f64; structure::COLUMNS] {
        &self.at_rest
    }

    /// Whether every point of the zone bore on the settled surface in the track at rest under
    /// gravity alone, by that solve's own contact set (`None` before a run). With the summary's
    /// `zone_contact_ratio_min` = 1 (every point bore in every row) the passage under the
    /// partial-contact pattern is the contact pattern's too: its solution satisfies the
    /// bilateral equations, which have one solution.
    pub fn zone_bears_at_rest(&self) -> Option<bool> {
        self.zone_bears_at_rest
    }

    /// Keeps no envelopes along the track from now on (for a caller that does not write them:
    /// taking them costs a pass over every node per row). The rows are unchanged.
    pub fn without_envelope(&mut self) {
        self.envelope = None;
    }

    /// The envelopes along the track over the rows recorded (finite elements), with the static
    /// state under gravity alone.
    pub fn envelope(&self) -> Option<&Envelope> {
        self.envelope.as_ref()
    }

    /// The wheel positions of the last step, m.
    pub fn wheel_x(&self) -> &[f64] {
        &self.x
    }
}
