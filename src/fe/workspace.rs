//! The scratch of the finite-element track's solves and steps: every buffer a static solve, a
//! time step or the contact iteration writes and reads again within the call, sized once when
//! the track is assembled, so that nothing allocates inside a step.
//!
//! As faer's kernels take a caller's workspace beside the matrices they read, the track's
//! solves take this beside the model: [`FeSystem`](super::FeSystem) holds the model (its
//! parameters, mesh, matrices, factors and state) and one `Workspace`. Nothing here is the
//! model's state: the history terms `wm`, `wc` are a cache of the state's, valid for the step
//! size `history_dt` only (NaN after the state changed otherwise than by a step), and the last
//! solve's solution (`r` or `q_t`, `q_v`) is what the step copies into the state.

use faer::Mat;

use super::WheelWork;
use super::chain::{B, Path};
use super::fallback::Fallback;

/// The buffers of a solve and a step (see the module's docs). Track vectors are node-major,
/// six unknowns per node; `n` counts the vehicle's unknowns and the track's.
pub(super) struct Workspace {
    /// The track's right-hand side, then (forward and backward substituted) its solution.
    pub(super) r: Vec<f64>,
    /// A second track vector: the zone's displacements of a trial, the fallback's products.
    pub(super) scratch: Vec<f64>,
    /// The forward-substituted right-hand side over the factor's tail, before the zone's trial.
    pub(super) tail_rhs: Vec<f64>,
    /// The history terms a0 q + a2 v + a3 a and a1 q + a4 v + a5 a of the state (n each).
    pub(super) wm: Vec<f64>,
    pub(super) wc: Vec<f64>,
    /// The vehicle's right-hand side.
    pub(super) rv: Mat<f64>,
    /// The displacements before the step.
    pub(super) q_old: Vec<f64>,
    /// Each wheel's column L⁻¹ b, a short path of the tree.
    pub(super) paths: Vec<Path>,
    /// The wheels' part of a solve.
    pub(super) wheel: WheelWork,
    /// The zone points' load offsets of the step (the subgrade's damping history and the
    /// settlement).
    pub(super) dz: Vec<f64>,
    /// The base's displacement at the zone points: this trial's and the last.
    pub(super) uz: Vec<f64>,
    pub(super) uz_prev: Vec<f64>,
    /// The zone points' forces.
    pub(super) fz: Vec<f64>,
    /// The zone's trial set, the next one and the one before.
    pub(super) set: Vec<bool>,
    pub(super) new_set: Vec<bool>,
    pub(super) set_before: Vec<bool>,
    /// The wheels' contact set of the trial before.
    pub(super) wheel_before: Vec<bool>,
    /// Zone springs and offsets of the present trial (stiffness 0 where a point is off).
    pub(super) zk: Vec<f64>,
    pub(super) zd: Vec<f64>,
    /// Ramp stiffness of each zone point (the fallback's).
    pub(super) zramp: Vec<f64>,
    /// The solution of the last solve: track (node-major) and vehicle.
    pub(super) q_t: Vec<f64>,
    pub(super) q_v: Mat<f64>,
    /// The right-hand side before forward substitution: track and vehicle.
    pub(super) rhs_t: Vec<f64>,
    pub(super) rhs_v: Vec<f64>,
    /// A track vector of the fallback's energy (the effective matrix times an increment).
    pub(super) adq: Vec<f64>,
    /// The fallback's own buffers.
    pub(super) fallback: Fallback,
    /// Whether the last solve's track solution is in `r` (else in `q_t`).
    pub(super) solution_in_r: bool,
    /// The step size `wm`, `wc` hold the history terms of the state for (NaN when the state
    /// changed otherwise than by a step).
    pub(super) history_dt: f64,
}

impl Workspace {
    /// The buffers for a track of `nodes` nodes with `nz` zone points, `nw` wheels and a
    /// vehicle of `nv` unknowns.
    pub(super) fn new(nodes: usize, nz: usize, nw: usize, nv: usize) -> Self {
        let n = nv + nodes * B;
        Self {
            r: vec![0.0; nodes * B],
            scratch: vec![0.0; nodes * B],
            tail_rhs: vec![0.0; nodes * B],
            wm: vec![0.0; n],
            wc: vec![0.0; n],
            rv: Mat::zeros(nv, 1),
            q_old: vec![0.0; n],
            paths: (0..nw).map(|_| Path::with_capacity(nodes)).collect(),
            wheel: WheelWork::new(nw),
            dz: vec![0.0; nz],
            uz: vec![0.0; nz],
            uz_prev: vec![0.0; nz],
            fz: vec![0.0; nz],
            set: vec![false; nz],
            new_set: vec![false; nz],
            set_before: vec![false; nz],
            wheel_before: vec![false; nw],
            zk: vec![0.0; nz],
            zd: vec![0.0; nz],
            zramp: vec![0.0; nz],
            q_t: vec![0.0; nodes * B],
            q_v: Mat::zeros(nv, 1),
            rhs_t: vec![0.0; nodes * B],
            rhs_v: vec![0.0; nv],
            adq: vec![0.0; nodes * B],
            fallback: Fallback::new(nz, nw, nodes * B, nv),
            solution_in_r: true,
            history_dt: f64::NAN,
        }
    }
}
