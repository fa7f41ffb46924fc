//! The two-rail track: the symmetric and the antisymmetric part of a symmetric cross-section.
//!
//! A left rail (0, at y = +a) and a right rail (1, at y = −a), a = `track.rail_spacing` / 2,
//! on their own fastener rows; the slab and the base of full width bend and twist (St Venant,
//! G J, with the section's polar mass); the mortar and the subgrade are layers across the width.
//! Displacements are positive downward and a roll angle θ positive with the left side down, so
//! that a beam's deflection at the left rail is w + θ a and at the right rail w − θ a.
//!
//! The cross-section is symmetric, so the problem splits exactly into two independent chains of
//! the one-rail node layout ([`Part`]):
//!
//! ```text
//! symmetric      u_s = (u_L + u_R)/2, the slab's and the base's w: the one-rail track itself
//! antisymmetric  u_a = (u_L − u_R)/2, the slab's and the base's φ = θ a:
//!   rail    EI_r u_a'''' + m_r ü_a + K_rs (u_a − φ_s) … = wheel loads
//!   slab    −G_s J_s/(2a²) φ_s'' + I_ps/(2a²) φ̈_s + fastener − mortar = 0
//!   base    −G_h J_h/(2a²) φ_h'' + I_ph/(2a²) φ̈_h + mortar + subgrade = 0
//!   layers  mortar k_sh b_s²/(12 a²), subgrade k_g b_h²/(12 a²) on φ (b the full width,
//!           k the per-rail stiffness of today: a layer's k' b³/12 halved to one rail)
//! ```
//!
//! Each chain carries per rail half the full section's energy. A wheel load P on rail r loads
//! the symmetric chain with P/2 and the antisymmetric one with ±P/2 (+ left, − right), and a
//! rail's deflection is u_s ± u_a: equal loads on both rails leave the antisymmetric chain at
//! rest and the symmetric one carries, per rail, the one-rail track's loads.
//!
//! Outside the settlement zone the subgrade is a layer across the whole width in both chains.
//! Inside it the subgrade is sampled at each zone point along the track by
//! `numerics.zone_points_across` Gauss–Legendre points y_i across the base's width b (weights
//! ω_i, Σ ω_i = 1, β_i = y_i / a), each a spring on the base's deflection there, w + β_i φ,
//! switched by the pattern's rule at that point. With K = w_j k_g (the point's per-rail spring)
//! and A_i whether point i bears, the zone point's springs are
//!
//! ```text
//! symmetric      K Σ A_i ω_i          on w        coupling  K Σ A_i ω_i β_i  between w and φ
//! antisymmetric  K Σ A_i ω_i β_i²     on φ
//! ```
//!
//! When all bear (Σ ω_i β_i² = b²/(12 a²) for Gauss points: the layer's roll stiffness) or none
//! does, the coupling vanishes and the chains are independent — always so under the contact
//! and the gapped patterns. A settlement that varies linearly across the width
//! (`settlement.cross_ratio` ρ: s(x) (1 + ρ y / b_h)) enters through the points' offsets, its
//! mean in the symmetric chain's and its slope in the antisymmetric chain's. Under the
//! partial-contact pattern one edge may lift while the other bears; the coupling then joins the
//! chains at those points only, and each trial set of the contact iteration is solved by
//! block Gauss–Seidel between the two chains' zone solves (each chain's springs in its factor's
//! tail, the coupling as a load from the other chain's last iterate), which converges for the
//! symmetric positive definite whole and costs two tail solves a pass. Where the trial sets
//! alternate, the fallback minimises both chains' energy together, as the one-rail track's does.

mod forces;
mod passage;
mod receptance;

pub use forces::TwoRailForces;
pub use passage::TwoRailSystem;
pub use receptance::{CoupledZone, TwoRailHarmonic};

use super::solve::max_change;
use super::{Effective, FeSystem, Part};
use crate::contact::{CYCLE_FACTOR, ZoneRule};
use crate::params::{Numerics, Settlement, TrackParams};
use crate::state::{Beam, Wheels};
use crate::{SolveError, StepInfo};

/// Most Gauss–Seidel passes between the two chains for one trial set.
const MAX_PASSES: usize = 100_000;

/// Most iterations of the fallback ([`robust`]) in one solve; it usually needs a handful.
const FALLBACK_ITERATIONS: usize = 100;

/// Why the two-rail passage refuses given wheel forces.
pub const TWO_RAIL_FORCES: &str = "the two-rail passage solves its wheels as contact springs; \
    given wheel forces on two rails run in SlabTrackForceTwoRail";

/// Rail numbers: 0 the left rail, 1 the right rail.
pub const LEFT: usize = 0;
/// The right rail.
pub const RIGHT: usize = 1;

/// The two-rail finite-element track under given wheel loads.
pub struct TwoRailTrack {
    sym: FeSystem,
    anti: FeSystem,
    /// +1 for a wheel on the left rail, −1 on the right.
    sign: Vec<f64>,
    /// Half the rail spacing a, m.
    half_spacing: f64,
    // Workspaces, sized once.
    sym_loads: Vec<f64>,
    anti_loads: Vec<f64>,
    sym_compliance: Vec<f64>,
    anti_compliance: Vec<f64>,
    /// The zone's points across the width: β_i = y_i / a and the weights ω_i.
    beta: Vec<f64>,
    omega: Vec<f64>,
    /// Per zone point along (major) and across: whether it bears, the settled surface there,
    /// its offset d_i in the force f_i = K ω_i (w + β_i φ) − d_i, and its force (N, per rail).
    edge_active: Vec<bool>,
    new_active: Vec<bool>,
    before_active: Vec<bool>,
    edge_surface: Vec<f64>,
    edge_offset: Vec<f64>,
    edge_force: Vec<f64>,
    /// The present trial's spring and offset of each point (0 where it is off).
    edge_k: Vec<f64>,
    edge_d: Vec<f64>,
    /// Per zone point along: the coupling spring and the iterates of w and φ.
    coupling: Vec<f64>,
    sym_offset: Vec<f64>,
    anti_offset: Vec<f64>,
    phi: Vec<f64>,
    w_prev: Vec<f64>,
    /// Gauss–Seidel passes of the last solve, all trial sets together.
    passes: usize,
    // The fallback's workspaces: each chain's iterate and full step, the zone's w and φ of
    // both, a product.
    qk_s: Vec<f64>,
    qk_a: Vec<f64>,
    qh_s: Vec<f64>,
    qh_a: Vec<f64>,
    uk: Vec<f64>,
    phik: Vec<f64>,
    uh: Vec<f64>,
    phih: Vec<f64>,
    edge_before: Vec<bool>,
    work: Vec<f64>,
    sym_fraction: Vec<f64>,
    anti_fraction: Vec<f64>,
    no_vehicle: faer::Mat<f64>,
}

/// Everything a restart of a [`TwoRailTrack`] needs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TwoRailState {
    /// The symmetric chain's state.
    pub symmetric: crate::state::SystemState,
    /// The antisymmetric chain's state.
    pub antisymmetric: crate::state::SystemState,
    /// Whether each zone point (along major, across minor) bears.
    pub bears: Vec<bool>,
    /// Each zone point's force, N per rail.
    pub forces: Vec<f64>,
}

/// Why a two-rail track cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TwoRailError {
    /// The track's parameters say one rail.
    #[error("track.rails = {0}: the two-rail track needs track.rails = 2")]
    Rails(usize),
    /// Fewer than two zone points across the width cannot carry the base's roll.
    #[error("numerics.zone_points_across = {0}: must be at least 2")]
    PointsAcross(usize),
}

impl TwoRailTrack {
    /// The track `params` (with `track.rails = 2`) on `settlement` with one wheel per entry of
    /// `rails`, each the rail it runs on ([`LEFT`] or [`RIGHT`]).
    ///
    /// # Panics
    /// If a rail number is neither 0 nor 1.
    pub fn new(
        params: &TrackParams,
        settlement: &Settlement,
        numerics: &Numerics,
        rails: &[usize],
    ) -> Result<Self, TwoRailError> {
        if params.rails != 2 {
            return Err(TwoRailError::Rails(params.rails));
        }
        let across = numerics.zone_points_across;
        if across < 2 {
            return Err(TwoRailError::PointsAcross(across));
        }
        let sign = rails
            .iter()
            .map(|&r| match r {
                LEFT => 1.0,
                RIGHT => -1.0,
                _ => panic!("rail {r}: a wheel runs on rail 0 (left) or 1 (right)"),
            })
            .collect();
        let nw = rails.len();
        let part = |p| FeSystem::new_part(params, settlement, None, numerics, nw, p);
        let sym = part(Part::Symmetric);
        let anti = part(Part::Antisymmetric);
        let a = 0.5 * params.rail_spacing;
        let half_width = params.base_width;
        let (nodes, weights) = gauss_legendre(across);
        let beta = nodes.iter().map(|&t| t * half_width / a).collect();
        let omega = weights.iter().map(|&w| 0.5 * w).collect();
        let nz = sym.zone.x.len();
        let nt = sym.mesh.nodes() * super::chain::B;
        // s(x, y) = s(x) (1 + ρ y / b_h) at y = β a.
        let rho = settlement.cross_ratio;
        let edge_surface = (0..nz * across)
            .map(|k| {
                let y = nodes[k % across] * half_width;
                sym.zone.surface[k / across] * (1.0 + rho * y / half_width)
            })
            .collect();
        Ok(Self {
            sym,
            anti,
            sign,
            half_spacing: a,
            sym_loads: vec![0.0; nw],
            anti_loads: vec![0.0; nw],
            sym_compliance: vec![0.0; nw * nw],
            anti_compliance: vec![0.0; nw * nw],
            beta,
            omega,
            edge_active: vec![false; nz * across],
            new_active: vec![false; nz * across],
            before_active: vec![false; nz * across],
            edge_surface,
            edge_offset: vec![0.0; nz * across],
            edge_force: vec![0.0; nz * across],
            edge_k: vec![0.0; nz * across],
            edge_d: vec![0.0; nz * across],
            coupling: vec![0.0; nz],
            sym_offset: vec![0.0; nz],
            anti_offset: vec![0.0; nz],
            phi: vec![0.0; nz],
            w_prev: vec![0.0; nz],
            passes: 0,
            qk_s: vec![0.0; nt],
            qk_a: vec![0.0; nt],
            qh_s: vec![0.0; nt],
            qh_a: vec![0.0; nt],
            uk: vec![0.0; nz],
            phik: vec![0.0; nz],
            uh: vec![0.0; nz],
            phih: vec![0.0; nz],
            edge_before: vec![false; nz * across],
            work: vec![0.0; nt],
            sym_fraction: vec![0.0; nz],
            anti_fraction: vec![0.0; nz],
            no_vehicle: faer::Mat::zeros(0, 1),
        })
    }

    /// Zone points across the width at each zone point along.
    pub fn points_across(&self) -> usize {
        self.beta.len()
    }

    /// Lateral positions of the zone's points across the width, m (left positive).
    pub fn across_y(&self) -> Vec<f64> {
        self.beta.iter().map(|b| b * self.half_spacing).collect()
    }

    /// Whether zone point `j` along, `i` across bears on the subgrade (state of the last solve).
    pub fn zone_bears(&self, j: usize, i: usize) -> bool {
        self.edge_active[j * self.beta.len() + i]
    }

    /// The force of zone point `j` along, `i` across on the subgrade, per rail (the two rails'
    /// share of the full width is twice it), N.
    pub fn zone_force(&self, j: usize, i: usize) -> f64 {
        self.edge_force[j * self.beta.len() + i]
    }

    /// The force of zone point `j` along, `i` across per unit of its share ω_i of the width
    /// (per rail, N): over the length the point stands for and the half width, the pressure
    /// at the interface there.
    pub fn zone_force_per_share(&self, j: usize, i: usize) -> f64 {
        self.edge_force[j * self.beta.len() + i] / self.omega[i]
    }

    /// Gauss–Seidel passes between the two chains in the last solve (all its trial sets).
    pub fn passes(&self) -> usize {
        self.passes
    }

    /// The symmetric part: the one-rail track carrying the mean of the two rails' loads.
    pub fn symmetric(&self) -> &FeSystem {
        &self.sym
    }

    /// The symmetric part, to set its running surface (the rails' irregularity).
    pub fn symmetric_mut(&mut self) -> &mut FeSystem {
        &mut self.sym
    }

    /// The antisymmetric part.
    pub fn antisymmetric(&self) -> &FeSystem {
        &self.anti
    }

    /// The antisymmetric part, mutable.
    pub fn antisymmetric_mut(&mut self) -> &mut FeSystem {
        &mut self.anti
    }

    /// Copies the zone points' bearing set and forces into `bears` and `forces` (of the
    /// track's shape, [`TwoRailTrack::state`]).
    pub fn copy_zone(&self, bears: &mut [bool], forces: &mut [f64]) {
        bears.copy_from_slice(&self.edge_active);
        forces.copy_from_slice(&self.edge_force);
    }

    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.sign.len()
    }

    /// The rail wheel `w` runs on.
    pub fn rail_of(&self, w: usize) -> usize {
        if self.sign[w] > 0.0 { LEFT } else { RIGHT }
    }

    /// Time of the state, s.
    pub fn time(&self) -> f64 {
        self.sym.state.time
    }

    fn split(&mut self, loads: &[f64]) {
        assert_eq!(loads.len(), self.sign.len(), "one load per wheel");
        for (((s, a), &p), &sg) in self
            .sym_loads
            .iter_mut()
            .zip(self.anti_loads.iter_mut())
            .zip(loads)
            .zip(&self.sign)
        {
            *s = 0.5 * p;
            *a = 0.5 * sg * p;
        }
    }

    /// The static equilibrium under gravity with wheel w pressing on its rail at `x[w]` with
    /// `loads[w]` (N).
    pub fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        assert_eq!(x.len(), loads.len(), "one load per wheel");
        self.split(loads);
        let mut es = match self.sym.statics.take() {
            Some(e) => e,
            None => self.sym.effective(None)?,
        };
        let mut ea = match self.anti.statics.take() {
            Some(e) => e,
            None => self.anti.effective(None)?,
        };
        self.sym.locate_wheels(x);
        self.anti.locate_wheels(x);
        let out = self.statics_with(&mut es, &mut ea, x);
        self.sym.statics = Some(es);
        self.anti.statics = Some(ea);
        out
    }

    fn statics_with(
        &mut self,
        es: &mut Effective,
        ea: &mut Effective,
        x: &[f64],
    ) -> Result<StepInfo, SolveError> {
        let (ls, la) = (
            Wheels::Loads(&self.sym_loads),
            Wheels::Loads(&self.anti_loads),
        );
        self.sym.statics_begin(es, ls);
        self.anti.statics_begin(ea, la);
        let (it, residual) = coupled_iterate(self, es, ea, false, true)?;
        let (ls, la) = (
            Wheels::Loads(&self.sym_loads),
            Wheels::Loads(&self.anti_loads),
        );
        let s = self.sym.statics_end(x, ls, false, it, residual, false)?;
        let a = self.anti.statics_end(x, la, false, it, residual, false)?;
        Ok(both(s, a))
    }

    /// One Newmark step of `dt` under the wheel loads `loads` (N) held over it, the wheels at
    /// `x` at its end.
    pub fn step_loads(
        &mut self,
        dt: f64,
        x: &[f64],
        loads: &[f64],
    ) -> Result<StepInfo, SolveError> {
        assert_eq!(x.len(), loads.len(), "one load per wheel");
        self.split(loads);
        let fs = self.sym.factor_index(dt)?;
        let mut es = self.sym.factors.swap_remove(fs);
        let fa = match self.anti.factor_index(dt) {
            Ok(i) => i,
            Err(e) => {
                self.sym.factors.push(es);
                return Err(e);
            }
        };
        let mut ea = self.anti.factors.swap_remove(fa);
        let out = self.step_with(&mut es, &mut ea, x);
        self.sym.factors.push(es);
        self.anti.factors.push(ea);
        out
    }

    fn step_with(
        &mut self,
        es: &mut Effective,
        ea: &mut Effective,
        x: &[f64],
    ) -> Result<StepInfo, SolveError> {
        self.sym.step_begin(es, x, None, Some(&self.sym_loads));
        self.anti.step_begin(ea, x, None, Some(&self.anti_loads));
        let cold = self.sym.numerics.warm_start == 0;
        let (it, residual) = coupled_iterate(self, es, ea, true, cold)?;
        let s = self
            .sym
            .step_end(es, Wheels::Loads(&self.sym_loads), it, residual, false);
        let a = self
            .anti
            .step_end(ea, Wheels::Loads(&self.anti_loads), it, residual, false);
        Ok(both(s, a))
    }

    fn rail_sign(rail: usize) -> f64 {
        match rail {
            LEFT => 1.0,
            RIGHT => -1.0,
            _ => panic!("rail {rail}: 0 (left) or 1 (right)"),
        }
    }

    /// Deflection of `beam` at `x` under `rail` (the rail itself, or the slab's or the base's
    /// edge below the rail's fastener row), m.
    pub fn deflection(&self, beam: Beam, rail: usize, x: f64) -> f64 {
        self.sym.beam_value(x, beam, &self.sym.state.q)
            + Self::rail_sign(rail) * self.anti.beam_value(x, beam, &self.anti.state.q)
    }

    /// Rail `rail`'s displacement at `x` interpolated from the nodes, m.
    pub fn rail_displacement(&self, rail: usize, x: f64) -> f64 {
        self.deflection(Beam::Rail, rail, x)
    }

    /// The running surface under wheel `w` at `x`, m: its rail with the interior deflection
    /// under the wheel's own load of the last solve, and the irregularity.
    pub fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64 {
        self.sym.wheel_rail_displacement(w, x)
            + self.sign[w] * self.anti.wheel_rail_displacement(w, x)
    }

    /// A copy of the state: both chains' and the zone points' bearing sets and forces.
    pub fn state(&self) -> TwoRailState {
        TwoRailState {
            symmetric: self.sym.state.clone(),
            antisymmetric: self.anti.state.clone(),
            bears: self.edge_active.clone(),
            forces: self.edge_force.clone(),
        }
    }

    /// Restores a state taken from a track of the same shape; false (and nothing changed) if
    /// its shape differs.
    pub fn restore(&mut self, state: &TwoRailState) -> bool {
        if !(self.sym.state.same_shape(&state.symmetric)
            && self.anti.state.same_shape(&state.antisymmetric)
            && state.bears.len() == self.edge_active.len()
            && state.forces.len() == self.edge_force.len())
        {
            return false;
        }
        self.sym.restore(&state.symmetric);
        self.anti.restore(&state.antisymmetric);
        self.edge_active.copy_from_slice(&state.bears);
        self.edge_force.copy_from_slice(&state.forces);
        true
    }

    /// The slab's roll angle at `x`, rad (positive with the left side down).
    pub fn slab_roll(&self, x: f64) -> f64 {
        self.anti.beam_value(x, Beam::Slab, &self.anti.state.q) / self.half_spacing
    }

    /// The base's roll angle at `x`, rad (positive with the left side down).
    pub fn base_roll(&self, x: f64) -> f64 {
        self.anti.beam_value(x, Beam::Base, &self.anti.state.q) / self.half_spacing
    }

    /// The track's compliance at the wheels at `x` (row-major n × n, m/N): `out[i n + j]` =
    /// ∂w_i/∂P_j, w_i the running surface under wheel i, at the end of a step of `dt` under
    /// loads held over it (`None`: the static problem). Both parts' compliances S and A (each
    /// per unit load on its chain) combine as (S_ij + s_i s_j A_ij)/2, s = ±1 by rail: the cross
    /// terms of two wheels on different rails are (S − A)/2. The zone's points hold the last
    /// solve's contact set; where a zone point bears on one side and not on the other, the two
    /// parts' coupling there is left out (each part keeps its own springs of the points that
    /// bear), so the compliance is exact while every zone point bears alike across the width
    /// and an approximation otherwise.
    pub fn load_compliance(
        &mut self,
        dt: Option<f64>,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<(), SolveError> {
        let nw = self.sign.len();
        let n = self.beta.len();
        let full: f64 = (0..n)
            .map(|i| self.omega[i] * self.beta[i] * self.beta[i])
            .sum();
        for j in 0..self.sym.zone.x.len() {
            let (mut fs, mut fa) = (0.0, 0.0);
            for i in 0..n {
                if self.edge_active[j * n + i] {
                    fs += self.omega[i];
                    fa += self.omega[i] * self.beta[i] * self.beta[i];
                }
            }
            self.sym_fraction[j] = fs;
            self.anti_fraction[j] = fa / full;
        }
        self.sym
            .load_compliance_with(dt, x, &mut self.sym_compliance, Some(&self.sym_fraction))?;
        self.anti.load_compliance_with(
            dt,
            x,
            &mut self.anti_compliance,
            Some(&self.anti_fraction),
        )?;
        for i in 0..nw {
            for j in 0..nw {
                let k = i * nw + j;
                out[k] = 0.5
                    * (self.sym_compliance[k]
                        + self.sign[i] * self.sign[j] * self.anti_compliance[k]);
            }
        }
        Ok(())
    }
}

/// The contact iteration of one solve of both chains (the two-rail counterpart of
/// `FeSystem::iterate` under given loads): each chain's right-hand side forward-substituted up
/// to its tail (`step_begin` / `statics_begin`), `dynamic` whether the damping's history terms
/// enter the points' offsets. The paper's trial-iterate rule on every point along and across,
/// each trial set solved by [`gauss_seidel`]. When the sets alternate (a point striking the
/// surface with its dashpot compressing has no consistent on/off state) or the iteration
/// reaches its cap, the law is taken continuous over a ramp of width e above the surface as in
/// the one-rail track's fallback, f = max(0, min(κ u − d, κ_r (u − s))), and its pieces are
/// iterated to a fixed point. On return each chain holds its solution (`solution_in_place`),
/// its zone forces and bearing set; the iterations and the last displacement change.
fn coupled_iterate(
    t: &mut TwoRailTrack,
    es: &mut Effective,
    ea: &mut Effective,
    dynamic: bool,
    cold: bool,
) -> Result<(u32, f64), SolveError> {
    t.first_trial_set(cold);
    t.zone_offsets(dynamic);
    let tol = t.sym.numerics.tolerance;
    let cap = t.sym.numerics.max_iterations;
    t.passes = 0;
    let mut residual = 0.0;
    let mut it = 0;
    let mut settled = false;
    while it < cap {
        it += 1;
        t.trial_springs(es.kz);
        gauss_seidel(t, es, ea, it)?;
        t.next_trial_set(es.kz);
        if it > 1 {
            residual = t.zone_change();
        }
        let same = t.new_active == t.edge_active;
        let cycling = it > 2 && t.new_active == t.before_active;
        if same || (it > 1 && residual < tol) || (cycling && residual < CYCLE_FACTOR * tol) {
            settled = true;
            break;
        }
        if cycling {
            break;
        }
        t.advance_trial_set();
    }
    if !settled {
        it += robust(t, es, ea, dynamic)? as usize;
        residual = tol;
    }
    if settled {
        t.sym.solution_in_place(es, Wheels::Loads(&t.sym_loads));
        t.anti.solution_in_place(ea, Wheels::Loads(&t.anti_loads));
    }
    // The points' forces and each chain's bearing set.
    t.zone_forces();
    Ok((it as u32, residual))
}

/// The regularised law's pieces at the zone displacements (w in the symmetric chain's `uz`, φ
/// in `phi`) into `edge_k`, `edge_d`, `edge_active`: off, the ramp κ_r (u − s) or the Kelvin
/// element κ u − d, whichever f = max(0, min(κ u − d, κ_r (u − s))) takes.
fn pieces(t: &mut TwoRailTrack, kz: f64) {
    let n = t.beta.len();
    let tol = t.sym.numerics.tolerance;
    for j in 0..t.sym.zone.x.len() {
        let big_k = t.sym.zone.weight[j] * kz;
        let (w, phi) = (t.sym.work.uz[j], t.phi[j]);
        for i in 0..n {
            let k = j * n + i;
            let (kk, d, s) = (big_k * t.omega[i], t.edge_offset[k], t.edge_surface[k]);
            let ramp = (kk * (s + tol) - d).max(kk * tol) / tol;
            let u = w + t.beta[i] * phi;
            let (fk, fr) = (kk * u - d, ramp * (u - s));
            (t.edge_k[k], t.edge_d[k]) = if fk.min(fr) <= 0.0 {
                (0.0, 0.0)
            } else if fr < fk {
                (ramp, ramp * s)
            } else {
                (kk, d)
            };
            t.edge_active[k] = t.edge_k[k] > 0.0;
        }
    }
}

/// The regularised law's force at point `k` (spring `kk`, offset `d`, surface `s`) for the
/// displacement `u`.
fn ramp_force(kk: f64, d: f64, s: f64, tol: f64, u: f64) -> f64 {
    let ramp = (kk * (s + tol) - d).max(kk * tol) / tol;
    (kk * u - d).min(ramp * (u - s)).max(0.0)
}

/// The two-rail counterpart of the one-rail track's semismooth Newton fallback: the step's
/// solution minimises the strictly convex energy Φ(q) = ½ qᵀAq − rᵀq + Σ ψ_i(b_iᵀq) of both
/// chains with the regularised law ψ_i' (see [`coupled_iterate`]); each iteration solves the
/// linear problem of the law's pieces at the present displacements ([`gauss_seidel`]) and moves
/// towards its solution by the step t ∈ (0, 1] that minimises Φ along the way (bisection on
/// Φ', which is nondecreasing along the line). Stops when the pieces of the full step agree
/// with its own displacements or no zone displacement moves by more than the tolerance. Leaves
/// the solution in each chain's `q_t`; the iterations.
fn robust(
    t: &mut TwoRailTrack,
    es: &mut Effective,
    ea: &mut Effective,
    dynamic: bool,
) -> Result<u32, SolveError> {
    let n = t.beta.len();
    let nz = t.sym.zone.x.len();
    let tol = t.sym.numerics.tolerance;
    // Each chain's right-hand side before forward substitution, into its `rhs_t`.
    for (chain, loads) in [(&mut t.sym, &t.sym_loads), (&mut t.anti, &t.anti_loads)] {
        std::mem::swap(&mut chain.work.r, &mut chain.work.rhs_t);
        if dynamic {
            let nv = chain.nv;
            chain.inertia.apply(
                &chain.gravity,
                &chain.work.wm[nv..],
                &chain.work.wc[nv..],
                &mut chain.work.r,
            );
            for (w, &pw) in loads.iter().enumerate() {
                chain.add_rail_load(w, pw);
            }
        } else {
            chain.static_rhs(Wheels::Loads(loads));
        }
        std::mem::swap(&mut chain.work.r, &mut chain.work.rhs_t);
    }
    // Start: the solution of the last trial set.
    full(t, es, ea, true);
    zone_values(t, true);
    for k in 1..=FALLBACK_ITERATIONS {
        pieces(t, es.kz);
        gauss_seidel(t, es, ea, k)?;
        full(t, es, ea, false);
        // Φ'(τ) along q_k + τ (q̂ − q_k): the chains' (1 − τ) δᵀ(A q_k − r) + τ δᵀ(A q̂ − r)
        // and the zone points' forces times their displacement change.
        let mut slope = [0.0f64; 2];
        for (chain, eff, qk, qh) in [
            (&t.sym, &*es, &t.qk_s, &t.qh_s),
            (&t.anti, &*ea, &t.qk_a, &t.qh_a),
        ] {
            for (q, s) in [(qk, 0usize), (qh, 1)] {
                t.work.fill(0.0);
                eff.a.mul_add(q, &mut t.work);
                slope[s] += t
                    .work
                    .iter()
                    .zip(&chain.work.rhs_t)
                    .zip(qh.iter().zip(qk))
                    .map(|((aq, r), (h, k))| (aq - r) * (h - k))
                    .sum::<f64>();
            }
        }
        zone_values(t, false);
        let dphi = |tau: f64, t: &TwoRailTrack| -> f64 {
            let mut d = (1.0 - tau) * slope[0] + tau * slope[1];
            for j in 0..nz {
                let big_k = t.sym.zone.weight[j] * es.kz;
                for i in 0..n {
                    let k = j * n + i;
                    let uk = t.uk[j] + t.beta[i] * t.phik[j];
                    let uh = t.uh[j] + t.beta[i] * t.phih[j];
                    let u = uk + tau * (uh - uk);
                    let f = ramp_force(
                        big_k * t.omega[i],
                        t.edge_offset[k],
                        t.edge_surface[k],
                        tol,
                        u,
                    );
                    d += f * (uh - uk);
                }
            }
            d
        };
        let tau = if dphi(1.0, t) <= 0.0 {
            1.0
        } else {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if dphi(mid, t) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            0.5 * (lo + hi)
        };
        // q_{k+1} = q_k + τ (q̂ − q_k); the move of the zone displacements.
        let mut moved = 0.0f64;
        for j in 0..nz {
            moved = moved
                .max(tau * (t.uh[j] - t.uk[j]).abs())
                .max(tau * (t.phih[j] - t.phik[j]).abs());
        }
        for (qk, qh) in [(&mut t.qk_s, &t.qh_s), (&mut t.qk_a, &t.qh_a)] {
            for (a, b) in qk.iter_mut().zip(qh) {
                *a += tau * (b - *a);
            }
        }
        // The pieces at the full step's own displacements: the same pieces solve it exactly.
        let exact = tau == 1.0 && {
            t.edge_before.copy_from_slice(&t.edge_active);
            t.sym.work.uz.copy_from_slice(&t.uh);
            t.phi.copy_from_slice(&t.phih);
            pieces(t, es.kz);
            t.edge_active == t.edge_before
        };
        zone_values(t, true);
        t.sym.work.uz.copy_from_slice(&t.uk);
        t.phi.copy_from_slice(&t.phik);
        if exact || moved <= tol {
            pieces(t, es.kz);
            t.sym.work.q_t.copy_from_slice(&t.qk_s);
            t.anti.work.q_t.copy_from_slice(&t.qk_a);
            t.sym.work.solution_in_r = false;
            t.anti.work.solution_in_r = false;
            return Ok(k as u32);
        }
    }
    Err(SolveError::ContactNotConverged {
        iterations: FALLBACK_ITERATIONS as u32,
        residual: f64::INFINITY,
    })
}

/// Both chains' whole solutions for the present forward substitution: into `qk_*` when
/// `start`, else into `qh_*`.
fn full(t: &mut TwoRailTrack, es: &Effective, ea: &Effective, start: bool) {
    let (qs, qa) = if start {
        (&mut t.qk_s, &mut t.qk_a)
    } else {
        (&mut t.qh_s, &mut t.qh_a)
    };
    t.sym
        .full_solution(es, Wheels::Loads(&t.sym_loads), qs, &mut t.no_vehicle);
    t.anti
        .full_solution(ea, Wheels::Loads(&t.anti_loads), qa, &mut t.no_vehicle);
}

/// The zone's w and φ of `qk_*` (into `uk`, `phik`, and `uz`, `phi` when `start`) or of
/// `qh_*` (into `uh`, `phih`).
fn zone_values(t: &mut TwoRailTrack, start: bool) {
    for j in 0..t.sym.zone.x.len() {
        if start {
            t.uk[j] = t.sym.zone.value(j, &t.qk_s);
            t.phik[j] = t.anti.zone.value(j, &t.qk_a);
            t.sym.work.uz[j] = t.uk[j];
            t.phi[j] = t.phik[j];
        } else {
            t.uh[j] = t.sym.zone.value(j, &t.qh_s);
            t.phih[j] = t.anti.zone.value(j, &t.qh_a);
        }
    }
}

impl TwoRailTrack {
    /// The first trial set across the width: every point under the bilateral law, none when
    /// the zone is off, under the unilateral law none on a cold start and the last solve's
    /// set otherwise.
    fn first_trial_set(&mut self, cold: bool) {
        match self.sym.rule {
            ZoneRule::Bilateral => self.edge_active.fill(true),
            ZoneRule::Off => self.edge_active.fill(false),
            ZoneRule::Unilateral if cold => self.edge_active.fill(false),
            ZoneRule::Unilateral => {}
        }
    }

    /// The points' offsets d_i = ω_i w_j (k_g s_i + c_g (history of w + β_i φ)), the history
    /// terms when `dynamic`, and φ's first iterate from the antisymmetric chain's state.
    fn zone_offsets(&mut self, dynamic: bool) {
        let n = self.beta.len();
        let (kg, cg) = (self.sym.layers.subgrade_k, self.sym.layers.subgrade_c);
        let (nvs, nva) = (self.sym.nv, self.anti.nv);
        for j in 0..self.sym.zone.x.len() {
            let wj = self.sym.zone.weight[j];
            let (hs, ha) = if dynamic {
                (
                    self.sym.zone.value(j, &self.sym.work.wc[nvs..]),
                    self.anti.zone.value(j, &self.anti.work.wc[nva..]),
                )
            } else {
                (0.0, 0.0)
            };
            for i in 0..n {
                let k = j * n + i;
                self.edge_offset[k] = self.omega[i]
                    * wj
                    * (kg * self.edge_surface[k] + cg * (hs + self.beta[i] * ha));
            }
            self.phi[j] = self.anti.zone.value(j, &self.anti.state.q[nva..]);
        }
    }

    /// The present trial's spring and offset at each point across the width (zero where the
    /// point is off), `kz` the zone's subgrade stiffness per metre of the factor.
    fn trial_springs(&mut self, kz: f64) {
        let n = self.beta.len();
        for j in 0..self.sym.zone.x.len() {
            let big_k = self.sym.zone.weight[j] * kz;
            for i in 0..n {
                let k = j * n + i;
                (self.edge_k[k], self.edge_d[k]) = if self.edge_active[k] {
                    (big_k * self.omega[i], self.edge_offset[k])
                } else {
                    (0.0, 0.0)
                };
            }
        }
    }

    /// The symmetric chain's zone offsets with the coupling's load from φ's last iterate.
    fn sym_coupling_offsets(&mut self) {
        for j in 0..self.sym.zone.x.len() {
            self.sym.work.zd[j] = self.sym_offset[j] - self.coupling[j] * self.phi[j];
        }
    }

    /// The end of a Gauss–Seidel pass between the chains: the largest change of either
    /// chain's zone displacements since the last pass, which become the last (φ, w).
    fn pass_change(&mut self) -> f64 {
        let change = max_change(&self.anti.work.uz, &self.phi)
            .max(max_change(&self.sym.work.uz, &self.w_prev));
        self.phi.copy_from_slice(&self.anti.work.uz);
        self.w_prev.copy_from_slice(&self.sym.work.uz);
        change
    }

    /// Whether the passes for one trial set are done: at once when no point couples the
    /// chains, else when a pass changed the displacements by at most a hundredth of the
    /// tolerance; an error after [`MAX_PASSES`] (`it` the contact iteration's count).
    fn pass_done(
        coupled: bool,
        passes: usize,
        change: f64,
        tol: f64,
        it: usize,
    ) -> Result<bool, SolveError> {
        if !coupled || (passes > 1 && change <= 0.01 * tol) {
            return Ok(true);
        }
        if passes == MAX_PASSES {
            return Err(SolveError::ContactNotConverged {
                iterations: it as u32,
                residual: change,
            });
        }
        Ok(false)
    }

    /// The next trial set across the width from this trial's displacements u = w + β_i φ:
    /// every point under the bilateral law, none when the zone is off, and under the
    /// unilateral law a point that reaches the settled surface with a compressive force.
    fn next_trial_set(&mut self, kz: f64) {
        let n = self.beta.len();
        let rule = self.sym.rule;
        for j in 0..self.sym.zone.x.len() {
            let big_k = self.sym.zone.weight[j] * kz;
            let (w, phi) = (self.sym.work.uz[j], self.phi[j]);
            for i in 0..n {
                let k = j * n + i;
                let u = w + self.beta[i] * phi;
                self.new_active[k] = match rule {
                    ZoneRule::Bilateral => true,
                    ZoneRule::Off => false,
                    ZoneRule::Unilateral => {
                        u - self.edge_surface[k] > 0.0
                            && big_k * self.omega[i] * u - self.edge_offset[k] > 0.0
                    }
                };
            }
        }
    }

    /// The largest change of the zone displacements (w, φ) since the last trial.
    fn zone_change(&self) -> f64 {
        max_change(&self.sym.work.uz, &self.sym.work.uz_prev)
            .max(max_change(&self.phi, &self.anti.work.uz_prev))
    }

    /// Takes the next trial set, keeping the present one and its displacements as the last.
    fn advance_trial_set(&mut self) {
        self.before_active.copy_from_slice(&self.edge_active);
        self.edge_active.copy_from_slice(&self.new_active);
        self.sym.work.uz_prev.copy_from_slice(&self.sym.work.uz);
        self.anti.work.uz_prev.copy_from_slice(&self.phi);
    }

    /// The present trial's springs summed into each chain's zone springs, their coupling and
    /// offsets (the first part of a Gauss–Seidel solve); whether any point couples the chains.
    fn sum_springs(&mut self) -> bool {
        let n = self.beta.len();
        let mut coupled = false;
        for j in 0..self.sym.zone.x.len() {
            let (mut ks, mut ka, mut kc, mut ds, mut da) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in 0..n.div_ceil(2) {
                let m = n - 1 - i;
                let pair: &[usize] = if m == i { &[i] } else { &[i, m] };
                let (mut pc, mut pa) = (0.0, 0.0);
                for &q in pair {
                    let k = j * n + q;
                    let (kk, d) = (self.edge_k[k], self.edge_d[k]);
                    ks += kk;
                    pa += kk * self.beta[q] * self.beta[q];
                    pc += kk * self.beta[q];
                    ds += d;
                    da += self.beta[q] * d;
                }
                ka += pa;
                kc += pc;
            }
            self.sym.work.zk[j] = ks;
            self.anti.work.zk[j] = ka;
            self.coupling[j] = kc;
            self.sym_offset[j] = ds;
            self.anti_offset[j] = da;
            coupled |= kc != 0.0;
        }
        coupled
    }

    /// The zone points' forces of the last solve (w in the symmetric chain's `uz`, φ in `phi`)
    /// and each chain's bearing set and zone forces.
    fn zone_forces(&mut self) {
        let n = self.beta.len();
        for j in 0..self.sym.zone.x.len() {
            let (w, phi) = (self.sym.work.uz[j], self.phi[j]);
            let (mut fs, mut fa, mut any) = (0.0, 0.0, false);
            for i in 0..n {
                let k = j * n + i;
                let f = self.edge_k[k] * (w + self.beta[i] * phi) - self.edge_d[k];
                self.edge_force[k] = f;
                fs += f;
                fa += self.beta[i] * f;
                any |= self.edge_active[k];
            }
            self.sym.work.fz[j] = fs;
            self.anti.work.fz[j] = fa;
            self.sym.work.set[j] = any;
            self.anti.work.set[j] = any;
        }
    }
}

/// One trial set's solve: the zone points' springs `edge_k` and offsets `edge_d` summed into
/// each chain's springs and the coupling between them, then Gauss–Seidel passes between the
/// chains' zone solves (each with the other's last iterate in its offsets) until neither w
/// nor φ at a zone point changes by more than 1 % of the contact tolerance. Leaves w in the
/// symmetric chain's `uz`, φ in `phi`.
fn gauss_seidel(
    t: &mut TwoRailTrack,
    es: &mut Effective,
    ea: &mut Effective,
    it: usize,
) -> Result<(), SolveError> {
    let nz = t.sym.zone.x.len();
    let tol = t.sym.numerics.tolerance;
    let coupled = t.sum_springs();
    let mut passes = 0;
    loop {
        passes += 1;
        t.sym_coupling_offsets();
        t.sym.prepare_tail(es)?;
        t.sym.tail_displacements(es, false);
        for j in 0..nz {
            t.anti.work.zd[j] = t.anti_offset[j] - t.coupling[j] * t.sym.work.uz[j];
        }
        t.anti.prepare_tail(ea)?;
        t.anti.tail_displacements(ea, false);
        let change = t.pass_change();
        if TwoRailTrack::pass_done(coupled, passes, change, tol, it)? {
            break;
        }
    }
    t.passes += passes;
    Ok(())
}

/// The `n` Gauss–Legendre nodes on [−1, 1] in increasing order (mirrored exactly: node
/// n − 1 − i is −node i) and their weights (sum 2), by Newton's method on P_n.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Root i from the right, from the Chebyshev-like first guess.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        let weight = 2.0 / ((1.0 - z * z) * dp * dp);
        x[n - 1 - i] = z;
        x[i] = -z;
        w[n - 1 - i] = weight;
        w[i] = weight;
    }
    if n % 2 == 1 {
        x[n / 2] = 0.0;
    }
    (x, w)
}

/// The information of one solve of both parts: the worst of each.
fn both(s: StepInfo, a: StepInfo) -> StepInfo {
    StepInfo {
        iterations: s.iterations.max(a.iterations),
        residual: s.residual.max(a.residual),
        contact_points: s.contact_points,
        substeps: s.substeps,
        fallbacks: s.fallbacks + a.fallbacks,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Pattern, Scenario};

    /// Gauss–Legendre rules against known nodes and exact integrals: two points at ±1/√3 with
    /// weight 1; n points integrate x^(2n−2) exactly, 2/(2n − 1) (round-off 1e-14).
    #[test]
    fn gauss_legendre_rules() {
        let (x, w) = gauss_legendre(2);
        assert!((x[1] - 1.0 / 3f64.sqrt()).abs() < 1e-15 && x[0] == -x[1]);
        assert!((w[0] - 1.0).abs() < 1e-14 && (w[1] - 1.0).abs() < 1e-14);
        for n in 2..=16 {
            let (x, w) = gauss_legendre(n);
            let p = (2 * n - 2) as i32;
            let sum: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p)).sum();
            assert!((sum - 2.0 / (p + 1) as f64).abs() < 1e-14, "n = {n}: {sum}");
            assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14, "n = {n}");
            for i in 0..n {
                assert_eq!(x[i], -x[n - 1 - i], "n = {n}: mirrored");
            }
        }
    }

    /// The residual of the full two-rail static equations at the solution, relative to the
    /// largest load (gravity and wheels): both chains' K q − g − P + the zone's point forces
    /// evaluated from the solution's own w and φ (not the Gauss–Seidel iterates), and the
    /// contact rule's complementarity at every point along and across.
    fn static_residual(t: &TwoRailTrack, x: &[f64]) -> f64 {
        let n = t.beta.len();
        let kg = t.sym.layers.subgrade_k;
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        let qs = &t.sym.state.q[t.sym.nv..];
        let qa = &t.anti.state.q[t.anti.nv..];
        for (chain, loads, symmetric) in [
            (&t.sym, &t.sym_loads, true),
            (&t.anti, &t.anti_loads, false),
        ] {
            let q = if symmetric { qs } else { qa };
            let mut r = vec![0.0; q.len()];
            chain.k.mul_add(q, &mut r);
            let mut f = chain.gravity.clone();
            for (w, &xw) in x.iter().enumerate() {
                let (e, xi) = chain.mesh.locate(xw);
                let sh = chain.rail_shapes(e, xi);
                let s = super::super::chain::Slot::RailW as usize;
                f[e * super::super::chain::B + s] += loads[w] * sh[0];
                f[e * super::super::chain::B + s + 1] += loads[w] * sh[1];
                f[(e + 1) * super::super::chain::B + s] += loads[w] * sh[2];
                f[(e + 1) * super::super::chain::B + s + 1] += loads[w] * sh[3];
            }
            for j in 0..t.sym.zone.x.len() {
                let (w, phi) = (t.sym.zone.value(j, qs), t.anti.zone.value(j, qa));
                let big_k = t.sym.zone.weight[j] * kg;
                let mut force = 0.0;
                for i in 0..n {
                    let k = j * n + i;
                    let u = w + t.beta[i] * phi;
                    let d = t.omega[i] * t.sym.zone.weight[j] * kg * t.edge_surface[k];
                    let fi = big_k * t.omega[i] * u - d;
                    if t.edge_active[k] {
                        assert!(
                            u - t.edge_surface[k] > -1e-9 && fi > -1e-3,
                            "bearing {j} {i}"
                        );
                        force += if symmetric { fi } else { t.beta[i] * fi };
                    } else if t.sym.rule == ZoneRule::Unilateral {
                        assert!(u - t.edge_surface[k] < 1e-9 || fi < 1e-3, "lifted {j} {i}");
                    }
                }
                chain.zone.add(j, force, &mut r);
            }
            for (ri, fi) in r.iter().zip(&f) {
                worst = worst.max((ri - fi).abs());
                scale = scale.max(fi.abs());
            }
        }
        worst / scale
    }

    /// A one-sided trough (the left edge settled 15 mm, the right edge not, partial contact)
    /// under the default car's static loads on both rails, and under the loads on the left
    /// rail only: the coupled zone solve satisfies the full two-rail equations to 1e-8 of the
    /// largest load (the Gauss–Seidel passes stop at a change of 1e-11 m, where a point's
    /// spring of up to 1.4e7 N/m leaves 1.4e-4 N, 2e-9 of the load; measured 5.6e-10 and
    /// 4.8e-10), and the contact rule holds at every point; the trough lets the left edge lift
    /// where the right one bears.
    #[test]
    fn one_sided_trough_solves_the_coupled_equations() {
        let mut s = Scenario::default();
        s.track.rails = 2;
        s.settlement.depth = 0.0075;
        s.settlement.cross_ratio = 1.0;
        s.settlement.pattern = Pattern::Partial;
        s.validate().unwrap();
        let numerics = s.numerics.resolved(&s.track);
        let nw = s.vehicle.n_wheels();
        let rails: Vec<usize> = (0..2 * nw).map(|k| k % 2).collect();
        let x: Vec<f64> = (0..2 * nw)
            .map(|k| 60.0 - s.vehicle.wheel_offset(k / 2) + 2.5)
            .collect();
        let p0 = s.vehicle.static_wheel_load();
        for left_only in [false, true] {
            let loads: Vec<f64> = (0..2 * nw)
                .map(|k| if left_only && k % 2 == 1 { 0.0 } else { p0 })
                .collect();
            let mut t = TwoRailTrack::new(&s.track, &s.settlement, &numerics, &rails).unwrap();
            t.equilibrate_loads(&x, &loads).unwrap();
            let r = static_residual(&t, &x);
            assert!(r < 1e-8, "residual {r:e}");
            let n = t.points_across();
            let nz = t.sym.zone.x.len();
            let left_off = (0..nz).filter(|&j| !t.zone_bears(j, n - 1)).count();
            let right_off = (0..nz).filter(|&j| !t.zone_bears(j, 0)).count();
            assert!(left_off > right_off, "{left_off} {right_off}");
            eprintln!(
                "left only {left_only}: residual {r:e}, passes {}, lifted points left {left_off} right {right_off} of {nz}, roll {:e}",
                t.passes(),
                t.base_roll(60.0)
            );
        }
    }

    /// The residual of the full two-rail equations of a Newmark step at its solution, relative
    /// to the largest term of the right-hand side: both chains' A q − (g + M w_m + C w_c + P)
    /// plus the zone's point forces, evaluated from the solution's own w and φ with the law's
    /// pieces the solve ended on (`history`: the w_m, w_c the step was taken with).
    fn step_residual(
        t: &TwoRailTrack,
        dt: f64,
        x: &[f64],
        history: &[(Vec<f64>, Vec<f64>); 2],
    ) -> f64 {
        let n = t.beta.len();
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        let qs = &t.sym.state.q;
        let qa = &t.anti.state.q;
        for (c, (chain, loads)) in [(&t.sym, &t.sym_loads), (&t.anti, &t.anti_loads)]
            .into_iter()
            .enumerate()
        {
            let eff = chain
                .factors
                .iter()
                .find(|f| f.nm.is_some_and(|nm| nm.dt == dt))
                .expect("the step's factor");
            let q = if c == 0 { qs } else { qa };
            let mut r = vec![0.0; q.len()];
            eff.a.mul_add(q, &mut r);
            let mut f = vec![0.0; q.len()];
            chain
                .inertia
                .apply(&chain.gravity, &history[c].0, &history[c].1, &mut f);
            for (w, &xw) in x.iter().enumerate() {
                let (e, xi) = chain.mesh.locate(xw);
                let sh = chain.rail_shapes(e, xi);
                let s0 = super::super::chain::Slot::RailW as usize;
                let b = super::super::chain::B;
                f[e * b + s0] += loads[w] * sh[0];
                f[e * b + s0 + 1] += loads[w] * sh[1];
                f[(e + 1) * b + s0] += loads[w] * sh[2];
                f[(e + 1) * b + s0 + 1] += loads[w] * sh[3];
            }
            for j in 0..t.sym.zone.x.len() {
                let (w, phi) = (t.sym.zone.value(j, qs), t.anti.zone.value(j, qa));
                let mut force = 0.0;
                for i in 0..n {
                    let k = j * n + i;
                    let fi = t.edge_k[k] * (w + t.beta[i] * phi) - t.edge_d[k];
                    force += if c == 0 { fi } else { t.beta[i] * fi };
                }
                chain.zone.add(j, force, &mut r);
            }
            for (ri, fi) in r.iter().zip(&f) {
                worst = worst.max((ri - fi).abs());
                scale = scale.max(fi.abs());
            }
        }
        worst / scale
    }

    /// 400 steps of the default car running into the one-sided trough with 1.2 P0 on the left
    /// rail and 0.8 P0 on the right: every 20th step's solution satisfies the full two-rail
    /// Newmark equations to 1e-8 of the right-hand side's largest term (the Gauss–Seidel
    /// passes stop at a change of 1e-11 m; measured 6.2e-13: in a step the mass dominates the
    /// subgrade springs and the passes converge fast), with zone points bearing differently
    /// across the width on the way.
    #[test]
    fn one_sided_trough_steps_solve_the_coupled_equations() {
        let mut s = Scenario::default();
        s.track.rails = 2;
        s.settlement.depth = 0.0075;
        s.settlement.cross_ratio = 1.0;
        let numerics = s.numerics.resolved(&s.track);
        let nw = 2 * s.vehicle.n_wheels();
        let rails: Vec<usize> = (0..nw).map(|k| k % 2).collect();
        let mut t = TwoRailTrack::new(&s.track, &s.settlement, &numerics, &rails).unwrap();
        let x0: Vec<f64> = (0..nw)
            .map(|k| 50.0 - s.vehicle.wheel_offset(k / 2))
            .collect();
        let p: Vec<f64> = (0..nw)
            .map(|k| s.vehicle.static_wheel_load() * if k % 2 == 0 { 1.2 } else { 0.8 })
            .collect();
        t.equilibrate_loads(&x0, &p).unwrap();
        let (dt, v) = (s.numerics.dt, s.vehicle.speed);
        let mut split = 0usize;
        let mut worst = 0.0f64;
        for step in 1..=400 {
            let x: Vec<f64> = x0.iter().map(|a| a + v * dt * step as f64).collect();
            // The history terms this step is taken with (the state's, for this step size).
            let history = [&t.sym, &t.anti].map(|c| {
                let nm = crate::newmark::Newmark::new(dt, numerics.beta, numerics.gamma);
                let st = &c.state;
                let wm: Vec<f64> = (0..st.q.len())
                    .map(|i| nm.a0 * st.q[i] + nm.a2 * st.v[i] + nm.a3 * st.a[i])
                    .collect();
                let wc: Vec<f64> = (0..st.q.len())
                    .map(|i| nm.a1 * st.q[i] + nm.a4 * st.v[i] + nm.a5 * st.a[i])
                    .collect();
                (wm, wc)
            });
            t.step_loads(dt, &x, &p).unwrap();
            if step % 20 == 0 {
                worst = worst.max(step_residual(&t, dt, &x, &history));
                let n = t.points_across();
                split += (0..t.sym.zone.x.len())
                    .filter(|&j| t.zone_bears(j, 0) != t.zone_bears(j, n - 1))
                    .count();
            }
        }
        assert!(worst < 1e-8, "residual {worst:e}");
        assert!(split > 0, "no zone point bore differently across the width");
        eprintln!("one-sided trough, 400 steps: residual {worst:e}, split points seen {split}");
    }
}
