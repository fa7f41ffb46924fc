//! The master: initializes a connected system, steps it and records it ([`Master::run`]); the
//! system is connected by [`Master::build`] (`assembly`).
//!
//! Layout: every component (`Node`) owns preallocated value-reference and value buffers for
//! its connected inputs, its connected outputs and its recorded outputs; the interface vector
//! `u` has one entry per connection (the value its destination input receives), and `G(u)` maps
//! the current connected outputs through the connections (`factor · y + offset`). Nothing in
//! [`Master::run`]'s stepping loop allocates (the recorder is the caller's). See the crate docs
//! for the algorithms and the output-sampling convention.

use std::sync::Arc;
use std::time::Instant;

use crate::algorithm::extrapolate;
use crate::assembly::{self, Assembled};
use crate::exchange::{Link, Node};
use crate::interface_solver::InterfaceSolver;
pub use crate::settings::{DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE, Settings};
use crate::system_structure::{Connection, SystemStructure};
use crate::{
    Algorithm, CosimError, Extrapolation, MasterHooks, Recorder, StderrMasterHooks, StepTimes,
};

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// Communication steps taken.
    pub steps: usize,
    /// Iterations of the coupled initialization.
    pub init_iterations: usize,
    /// Final interface residual of the initialization.
    pub init_residual: f64,
    /// Most coupling iterations in one step (1 for the explicit algorithms).
    pub coupling_iterations_max: usize,
    /// Steps whose coupling iteration hit the cap before the tolerance.
    pub unconverged_steps: usize,
    /// Wall-clock time of initialization and stepping, s.
    pub wall_s: f64,
    /// Wall time of each communication step (its coupling, the recording of its row and the
    /// progress), s.
    pub step_times: StepTimes,
    /// Exchange / stepping order (component names).
    pub order: Vec<String>,
    /// Why the run ended before the stop time (a signal), if it did.
    pub stopped: Option<String>,
}

/// A loaded, connected system ready to run.
pub struct Master {
    pub(crate) nodes: Vec<Node>,
    pub(crate) links: Vec<Link>,
    pub(crate) order: Vec<usize>,
    pub(crate) settings: Settings,
    /// u: the value each connection delivers to its input.
    pub(crate) u: Vec<f64>,
    pub(crate) g: Vec<f64>,
    pub(crate) u_prev: Vec<f64>,
    /// Each lagged connection's value G at the communication point before the last (linear
    /// extrapolation).
    pub(crate) held: Vec<f64>,
    /// The step that ended at the last communication point, s (linear extrapolation).
    pub(crate) h_prev: f64,
    pub(crate) ranges: Vec<(f64, f64)>,
    pub(crate) lagged: Vec<bool>,
    pub(crate) jac: Vec<f64>,
    pub(crate) solver: InterfaceSolver,
    pub(crate) row: Vec<f64>,
    pub(crate) columns: Vec<String>,
    /// The variable connections run: the system's and those its terminal connections expand to.
    pub(crate) connections: Vec<Connection>,
    pub(crate) hooks: Arc<dyn MasterHooks>,
}

impl Master {
    /// Loads every component of `system`, checks connections and binds parameters, with
    /// messages and warnings to stderr ([`StderrMasterHooks`]).
    pub fn build(system: &SystemStructure, settings: Settings) -> Result<Master, CosimError> {
        Master::build_with(system, settings, Arc::new(StderrMasterHooks))
    }

    /// As [`Master::build`], with the host's `hooks` (messages, watchdog, stop requests).
    pub fn build_with(
        system: &SystemStructure,
        settings: Settings,
        hooks: Arc<dyn MasterHooks>,
    ) -> Result<Master, CosimError> {
        let Assembled {
            nodes,
            links,
            order,
            floors,
            ranges,
            lagged,
            columns,
            connections,
        } = assembly::assemble(system, &settings, &*hooks)?;
        let m = links.len();
        let mut u = vec![0.0; m];
        for (l, link) in links.iter().enumerate() {
            u[l] = nodes[link.dst].in_vals[link.dst_slot];
        }
        let ncols = columns.len();
        Ok(Master {
            nodes,
            links,
            order,
            solver: InterfaceSolver::new(floors, m.min(20)),
            u_prev: u.clone(),
            held: u.clone(),
            h_prev: settings.step,
            ranges,
            lagged,
            g: vec![0.0; m],
            u,
            jac: vec![0.0; m * m],
            row: vec![0.0; ncols],
            columns,
            connections,
            settings,
            hooks,
        })
    }
}

impl Master {
    /// Names of the recorded columns (`time`, the outputs, `cosim.iterations`).
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Records from now on only the outputs whose column names `keep` accepts, besides `time`
    /// and `cosim.iterations` ([`Master::columns`] then lists the columns kept). Outputs not
    /// recorded are not read at all, so an FMU that computes an output only when it is read
    /// (SlabTrack's structure) spares that work. Call it before [`Master::run`].
    pub fn record_only(&mut self, keep: impl Fn(&str) -> bool) {
        let last = self.columns.len() - 1;
        let mut to = vec![None; self.columns.len()];
        let mut columns = vec![self.columns[0].clone()];
        for (col, name) in self.columns.iter().enumerate().take(last).skip(1) {
            if keep(name) {
                to[col] = Some(columns.len());
                columns.push(name.clone());
            }
        }
        columns.push(self.columns[last].clone());
        for node in &mut self.nodes {
            let (vrs, cols): (Vec<u32>, Vec<usize>) = node
                .rec_vrs
                .iter()
                .zip(&node.rec_cols)
                .filter_map(|(&vr, &col)| to[col].map(|c| (vr, c)))
                .unzip();
            node.rec_vals = vec![0.0; vrs.len()];
            node.rec_vrs = vrs;
            node.rec_cols = cols;
            node.rec_other = node
                .rec_other
                .iter()
                .filter_map(|&(var, col)| to[col].map(|c| (var, c)))
                .collect();
        }
        self.row = vec![0.0; columns.len()];
        self.columns = columns;
    }

    /// The variable connections the master runs: the system's, then those its terminal
    /// connections expanded to.
    pub fn connections(&self) -> &[Connection] {
        &self.connections
    }

    /// The settings the master was built with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The components in the exchange / stepping order (see the crate docs).
    pub fn order(&self) -> Vec<&str> {
        self.order
            .iter()
            .map(|&c| self.nodes[c].inst.name())
            .collect()
    }

    /// Initializes and steps to the stop time, handing one row per communication point to
    /// `recorder` as it is computed (the first at the start time), and the progress after each
    /// step. On an error the rows computed so far have been recorded; when the hooks ask the
    /// run to stop, the row in hand is finished and the run ends with [`RunInfo::stopped`] set.
    /// The instances are terminated at the stop time (not after a stop or an error).
    pub fn run(&mut self, recorder: &mut dyn Recorder) -> Result<RunInfo, CosimError> {
        let s = self.settings.clone();
        let wall = Instant::now();
        let steps = steps_between(s.start, s.stop, s.step);
        let mut info = RunInfo {
            steps: 0,
            init_iterations: 0,
            init_residual: 0.0,
            coupling_iterations_max: 0,
            unconverged_steps: 0,
            wall_s: 0.0,
            step_times: StepTimes::for_steps(steps),
            order: self
                .order
                .iter()
                .map(|&c| self.nodes[c].inst.name().to_owned())
                .collect(),
            stopped: None,
        };

        let (iterations, residual) = self.initialize()?;
        info.init_iterations = iterations;
        info.init_residual = residual;
        self.exchange()?;
        self.u_prev.copy_from_slice(&self.u);
        self.held.copy_from_slice(&self.u);
        self.h_prev = s.step;
        self.record(s.start, 0, recorder)?;

        let result = (|| -> Result<(), CosimError> {
            for n in 0..steps {
                let step_start = Instant::now();
                if let Some(reason) = self.hooks.stop_requested() {
                    info.stopped = Some(reason);
                    break;
                }
                // t_n from the step count, so that round-off does not accumulate.
                #[allow(clippy::cast_precision_loss, reason = "step counts are far below 2^53")]
                let t = s.start + n as f64 * s.step;
                let h = if n + 1 == steps { s.stop - t } else { s.step };
                let iterations = match s.algorithm {
                    Algorithm::Jacobi => {
                        self.step_jacobi(t, h)?;
                        1
                    }
                    Algorithm::GaussSeidel => {
                        self.step_gauss_seidel(t, h)?;
                        1
                    }
                    Algorithm::Iterative => {
                        let (k, converged) = self.step_iterative(t, h)?;
                        if !converged {
                            info.unconverged_steps += 1;
                        }
                        k
                    }
                };
                info.coupling_iterations_max = info.coupling_iterations_max.max(iterations);
                info.steps = n + 1;
                self.record(t + h, iterations, recorder)?;
                recorder.progress(n + 1, steps);
                info.step_times.push(step_start.elapsed().as_secs_f64());
            }
            Ok(())
        })();
        info.wall_s = wall.elapsed().as_secs_f64();
        result?;
        if info.stopped.is_none() {
            for node in &mut self.nodes {
                node.inst.terminate()?;
            }
        }
        Ok(info)
    }

    /// Enter Initialization Mode, solve the coupled initial values, exit.
    fn initialize(&mut self) -> Result<(usize, f64), CosimError> {
        let s = &self.settings;
        for node in &mut self.nodes {
            node.inst
                .enter_initialization_mode(None, s.start, Some(s.stop))?;
        }
        let (tolerance, cap) = (s.tolerance, s.max_iterations.max(1));
        self.solver.reset();
        self.solver.clear_jacobian();
        self.solver.set_scale(&self.u);
        let mut residual = f64::INFINITY;
        let mut k = 0;
        if !self.links.is_empty() {
            loop {
                k += 1;
                if let Some(reason) = self.hooks.stop_requested() {
                    return Err(CosimError::Interrupted(reason));
                }
                self.evaluate_all()?;
                residual = self.solver.residual(&self.u, &self.g);
                if residual < tolerance {
                    break;
                }
                if k >= cap {
                    return Err(CosimError::NotConverged {
                        phase: "coupled initialization".into(),
                        iterations: k,
                        residual,
                        tolerance,
                    });
                }
                if self.nodes.iter().any(|n| n.sens.is_some()) {
                    // Newton on the loop: J = ∂G/∂u from the FMUs' directional derivatives at
                    // the current iterate (contact makes G piecewise linear, so J is refreshed
                    // every iteration rather than kept from the first).
                    self.assemble_jacobian(false)?;
                    self.solver.reset();
                    self.solver.set_jacobian(&self.jac, &self.u);
                }
                self.solver.update(&mut self.u, &self.g);
            }
            // Hand over the converged values G(u).
            self.u.copy_from_slice(&self.g);
            for c in 0..self.nodes.len() {
                self.set_inputs(c)?;
            }
        }
        for node in &mut self.nodes {
            node.inst.exit_initialization_mode()?;
        }
        Ok((k, if self.links.is_empty() { 0.0 } else { residual }))
    }

    /// Sets `u` on every component, reads every connected output, forms `g = G(u)`.
    fn evaluate_all(&mut self) -> Result<(), CosimError> {
        for i in 0..self.order.len() {
            let c = self.order[i];
            self.set_inputs(c)?;
        }
        for c in 0..self.nodes.len() {
            let node = &mut self.nodes[c];
            node.inst.get_real(&node.out_vrs, &mut node.out_vals)?;
        }
        for (l, link) in self.links.iter().enumerate() {
            self.g[l] = link.factor * self.nodes[link.src].out_vals[link.src_slot] + link.offset;
        }
        Ok(())
    }

    /// Writes `u` for the links into component `c` to its inputs.
    fn set_inputs(&mut self, c: usize) -> Result<(), CosimError> {
        let node = &mut self.nodes[c];
        for (slot, &l) in node.in_links.iter().enumerate() {
            node.in_vals[slot] = self.u[l];
        }
        Ok(node.inst.set_real(&node.in_vrs, &node.in_vals)?)
    }

    /// u for the links into `c` from the sources' current outputs.
    fn pull(&mut self, c: usize) {
        for &l in &self.nodes[c].in_links {
            let link = self.links[l];
            self.u[l] = link.factor * self.nodes[link.src].out_vals[link.src_slot] + link.offset;
        }
    }

    /// As [`Master::pull`] for a step of length `h`, with each lagged link's value extrapolated
    /// linearly to the step's end from the last two communication points and kept within its
    /// range ([`Extrapolation::Linear`]; the plain pull otherwise).
    fn pull_for_step(&mut self, c: usize, h: f64) {
        if self.settings.extrapolation == Extrapolation::None
            || self.settings.algorithm == Algorithm::Iterative
        {
            self.pull(c);
            return;
        }
        let ratio = h / self.h_prev;
        for &l in &self.nodes[c].in_links {
            let link = self.links[l];
            let now = link.factor * self.nodes[link.src].out_vals[link.src_slot] + link.offset;
            self.u[l] = if self.lagged[l] {
                let ahead = extrapolate(now, self.held[l], ratio, self.ranges[l]);
                self.held[l] = now;
                ahead
            } else {
                now
            };
        }
    }

    fn read_outputs(&mut self, c: usize) -> Result<(), CosimError> {
        let node = &mut self.nodes[c];
        Ok(node.inst.get_real(&node.out_vrs, &mut node.out_vals)?)
    }

    /// The exchange at a communication point, in dependency order: each component gets the
    /// outputs of those before it, then its own outputs are read (so direct feedthrough sees
    /// the new inputs); then inputs fed from later components (no feedthrough by construction
    /// of the order) are set.
    fn exchange(&mut self) -> Result<(), CosimError> {
        for i in 0..self.order.len() {
            let c = self.order[i];
            self.pull(c);
            self.set_inputs(c)?;
            self.read_outputs(c)?;
        }
        for c in 0..self.nodes.len() {
            if self.nodes[c].back_edge {
                self.pull(c);
                self.set_inputs(c)?;
            }
        }
        Ok(())
    }

    fn step_jacobi(&mut self, t: f64, h: f64) -> Result<(), CosimError> {
        if self.settings.extrapolation == Extrapolation::Linear {
            for c in 0..self.nodes.len() {
                self.pull_for_step(c, h);
                self.set_inputs(c)?;
            }
        }
        for node in &mut self.nodes {
            node.inst.do_step(t, h, false)?;
        }
        self.h_prev = h;
        self.exchange()
    }

    fn step_gauss_seidel(&mut self, t: f64, h: f64) -> Result<(), CosimError> {
        for i in 0..self.order.len() {
            let c = self.order[i];
            self.pull_for_step(c, h);
            self.set_inputs(c)?;
            self.nodes[c].inst.do_step(t, h, false)?;
            self.read_outputs(c)?;
        }
        self.h_prev = h;
        Ok(())
    }

    /// One implicitly coupled step: roll back and repeat until `u(t+h) = G(u(t+h))`.
    fn step_iterative(&mut self, t: f64, h: f64) -> Result<(usize, bool), CosimError> {
        let (tolerance, cap) = (self.settings.tolerance, self.settings.max_iterations.max(1));
        for node in &mut self.nodes {
            node.inst.save_state()?;
        }
        // No Jacobian preconditioner by default: the directional derivatives an FMU gives at a
        // communication point (SlabTrack's ∂F/∂z = K_H with the rail frozen, zero for a
        // component without feedthrough) are not the derivatives of the step map this
        // iteration solves (at 1e-3 s ∂F/∂z is 1.7e8 and ∂z/∂F −5e-10), and preconditioning
        // with them makes the iteration diverge; the scaled secant (IQN-ILS) updates converge.
        // With `interface_jacobian` (for FMUs whose derivatives are the step map's, such as the
        // force-coupled track's compliance) J is assembled after the first evaluation.
        self.solver.reset();
        self.solver.clear_jacobian();
        // Linear extrapolation of the interface as the first guess.
        for l in 0..self.u.len() {
            let now = self.u[l];
            self.u[l] = 2.0 * now - self.u_prev[l];
            self.u_prev[l] = now;
        }
        self.solver.set_scale(&self.u);
        let mut k = 0;
        let converged = loop {
            k += 1;
            if k > 1 {
                for node in &mut self.nodes {
                    node.inst.restore_state(t)?;
                }
            }
            for c in 0..self.nodes.len() {
                self.set_inputs(c)?;
            }
            let mut discarded = false;
            for node in &mut self.nodes {
                match node.inst.do_step(t, h, true) {
                    Ok(()) => {}
                    // A guess the component cannot step from (e.g. the track's contact
                    // iteration for wheels far off): roll back as for any unconverged step.
                    Err(e) if e.is_discard() => discarded = true,
                    Err(e) => return Err(e.into()),
                }
            }
            if discarded {
                break false;
            }
            for c in 0..self.nodes.len() {
                self.read_outputs(c)?;
            }
            for (l, link) in self.links.iter().enumerate() {
                self.g[l] =
                    link.factor * self.nodes[link.src].out_vals[link.src_slot] + link.offset;
            }
            if self.solver.residual(&self.u, &self.g) < tolerance {
                break true;
            }
            if k >= cap {
                break false;
            }
            if k == 1 && self.settings.interface_jacobian {
                self.assemble_jacobian(false)?;
                self.solver.set_jacobian(&self.jac, &self.u);
            }
            self.solver.update(&mut self.u, &self.g);
        };
        if !converged {
            // The interface iteration can stall where the contact sets switch within the step
            // (a non-smooth G); rather than carry an unconverged iterate, the step is taken
            // again by Gauss–Seidel from the saved states and counted as unconverged.
            for node in &mut self.nodes {
                node.inst.restore_state(t)?;
            }
            self.u.copy_from_slice(&self.u_prev);
            for c in 0..self.nodes.len() {
                self.set_inputs(c)?;
            }
            for c in 0..self.nodes.len() {
                self.read_outputs(c)?;
            }
            self.step_gauss_seidel(t, h)?;
            for (l, link) in self.links.iter().enumerate() {
                self.u[l] =
                    link.factor * self.nodes[link.src].out_vals[link.src_slot] + link.offset;
            }
            return Ok((k, false));
        }
        self.exchange()?;
        Ok((k, converged))
    }

    /// J = ∂G/∂u (row-major, links × links) from directional derivatives. In step mode only
    /// components with declared feedthrough are asked (the others' blocks are zero).
    fn assemble_jacobian(&mut self, feedthrough_only: bool) -> Result<(), CosimError> {
        self.jac.fill(0.0);
        let m = self.links.len();
        for c in 0..self.nodes.len() {
            let node = &mut self.nodes[c];
            if feedthrough_only && !node.feedthrough {
                continue;
            }
            let Some(sens) = node.sens.as_mut() else {
                continue;
            };
            let n_out = node.out_vrs.len();
            for j in 0..node.in_vrs.len() {
                sens.seed.fill(0.0);
                sens.seed[j] = 1.0;
                node.inst.directional_derivative(
                    &node.out_vrs,
                    &node.in_vrs,
                    &sens.seed,
                    &mut sens.column,
                )?;
                sens.jac[j * n_out..(j + 1) * n_out].copy_from_slice(&sens.column);
            }
        }
        for (row, link) in self.links.iter().enumerate() {
            let src = &self.nodes[link.src];
            let Some(sens) = src.sens.as_ref() else {
                continue;
            };
            if feedthrough_only && !src.feedthrough {
                continue;
            }
            let n_out = src.out_vrs.len();
            for (j, &col) in src.in_links.iter().enumerate() {
                self.jac[row * m + col] = link.factor * sens.jac[j * n_out + link.src_slot];
            }
        }
        Ok(())
    }

    fn record(
        &mut self,
        t: f64,
        iterations: usize,
        recorder: &mut dyn Recorder,
    ) -> Result<(), CosimError> {
        self.row[0] = t;
        for node in &mut self.nodes {
            if !node.rec_vrs.is_empty() {
                node.inst.get_real(&node.rec_vrs, &mut node.rec_vals)?;
            }
            for (k, &col) in node.rec_cols.iter().enumerate() {
                self.row[col] = node.rec_vals[k];
            }
            for &(var, col) in &node.rec_other {
                let v = &node.inst.model_description().variables[var];
                // Cloning a `Variable` would allocate; read through a copy of the two fields.
                let (vr, ty) = (v.vr, v.ty);
                self.row[col] = node.inst.get_scalar_as_f64(vr, ty)?;
            }
        }
        #[allow(clippy::cast_precision_loss, reason = "iteration counts are small")]
        let it = iterations as f64;
        let last = self.row.len() - 1;
        self.row[last] = it;
        recorder.record(&self.row).map_err(CosimError::Record)
    }
}

/// Number of communication steps from `start` to `stop` with step `h` (the last one may be
/// shorter; a remainder below 10⁻⁹ h is dropped).
pub fn steps_between(start: f64, stop: f64, h: f64) -> usize {
    if h.is_nan() || h <= 0.0 || stop.is_nan() || stop <= start {
        return 0;
    }
    let n = (stop - start) / h;
    let whole = n.floor();
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "positive and bounded by the run length"
    )]
    let count = if n - whole > 1e-9 {
        whole as usize + 1
    } else {
        whole as usize
    };
    count.max(1)
}
