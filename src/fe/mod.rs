//! The track by finite elements: work and memory per step grow linearly with its length.
//!
//! Rail, slabs and concrete base are Euler–Bernoulli beams of Hermite cubic elements on one
//! shared mesh (`mesh`): nodes at the track ends, the slab ends and every fastener, and no
//! element longer than the fastener spacing over `numerics.elements_per_bay`. Each node
//! carries the rail's, its slab's and the base's deflection and slope (`chain::Slot`). With
//! `rail.theory = timoshenko` the rail's elements are Timoshenko beams (`rail_beam`: shear and
//! rotary inertia, the slope slot then the section's rotation, the wheels' shapes and interior
//! compliance the element's own).
//!
//! ```text
//! rail:   EI_r w'''' + m_r ẅ = Σ wheels − Σ fasteners + m_r g      K, M consistent (Hermite)
//! slab:   EI_s w'''' + m_s ẅ + f_sh = Σ fasteners + m_s g           each slab its own nodes
//! base:   EI_h w'''' + m_h ẅ + f_g − f_sh = m_h g                   simply supported, like the rail
//! fastener at node i: K_rs (w_r − w_s) + C_rs (ẇ_r − ẇ_s)           node to node
//! mortar  f_sh = k_sh (w_s − w_h) + c_sh (ẇ_s − ẇ_h)                 ∫ N Nᵀ over the slab's elements
//! subgrade f_g = k_g (w_h − s) + c_g ẇ_h                            ∫ N Nᵀ outside the zone,
//!                                                                    contact points inside it
//! ```
//!
//! Inside the settlement zone the subgrade is sampled by the same contact points as in the
//! modal discretization (a spacing apart, midpoint rule), each a spring–dashpot on the base's
//! deflection there, switched by the pattern. The Newmark effective matrix
//! A = K + a0 M + a1 C is block tridiagonal and is factored once per step size in the tree
//! order of `chain::TreeFactor`, with the active zone points' springs inside the factor's
//! last part: the contact iteration on the zone refactors only the zone's nodes. The wheels —
//! moving, unilateral Hertz springs — stay outside A and are solved on the interface by the
//! Schur complement (diag(1/κ) + G) f = u₀ − d/κ with G = (L⁻¹B)ᵀ(L⁻¹B), each wheel's column
//! L⁻¹ b a short path of the tree (`chain::Path`).
//!
//! Given wheel loads (the force coupling, [`FeSystem::step_loads`]) are no springs: they enter
//! the right-hand side through the rail's shape functions at the wheels and need no wheel
//! Schur complement; the wheels' columns then give the track's compliance at the contacts
//! ([`FeSystem::load_compliance`]).
//!
//! A wheel between two nodes sees, besides the cubic interpolation of the rail's nodal
//! deflections, the rail's deflection inside the element clamped at its nodes under its own
//! load, a³b³/(3 EI l³) per newton (`hermite::interior_compliance`; the Timoshenko rail's in
//! `rail_beam`): the Hertz spring and
//! this compliance act in series, κ = 1/(1/K_H + c), so the wheel feels no element boundaries.
//! The vehicle, when part of the system, is its own small dense block, meeting the track only
//! through the wheels.

mod assembly;
mod chain;
mod fallback;
mod hermite;
mod inertia;
mod internal_forces;
mod mesh;
mod rail_beam;
pub mod rails;
mod receptance;
mod solve;
mod statics;
mod step;
mod track;
mod workspace;
mod zone;

pub use assembly::{Layers, Part};
pub use internal_forces::InternalForces;
pub use rails::{
    CoupledZone, TwoRailForces, TwoRailHarmonic, TwoRailState, TwoRailSystem, TwoRailTrack,
};
pub use receptance::{Harmonic, c64};
pub use zone::ZonePoints;

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};

use assembly::{Assembly, assemble};
use chain::{B, BlockTridiagonal, Slot, TailDelta, TreeFactor, node};
use inertia::MassDamping;
use mesh::Mesh;
use workspace::Workspace;

use crate::SolveError;
use crate::contact::{WheelSpring, ZoneRule};
use crate::excitation::irregularity::RailSurface;
use crate::newmark::{FACTOR_CACHE, Newmark};
use crate::params::{Numerics, Pattern, Settlement, TrackParams, VehicleParams};
use crate::state::{Beam, SystemState, Wheels};
use crate::vehicle;

/// Hertz's tangent stiffness vanishes with the force; a linearised step takes it no smaller
/// than at this force, N, so that a wheel off the rail can come back.
const HERTZ_FLOOR: f64 = 1e3;

/// A wheel's column is cut where it has fallen below this share of its largest entry (two
/// nodes in a row): far below round-off of the interface quantities it feeds.
const PATH_TOLERANCE: f64 = 1e-17;

/// Where a point of the track sits in the mesh, for reading fields there.
#[derive(Clone, Debug)]
pub struct FePoint {
    elem: usize,
    shape: [f64; 4],
    /// The rail's shapes (the Timoshenko rail's deflection shapes differ from the others').
    rail_shape: [f64; 4],
    slab: (usize, [f64; 4]),
}

/// One effective matrix and its factor, for one step size (or the static problem).
struct Effective {
    /// The Newmark constants; `None` for the static problem (A = K).
    nm: Option<Newmark>,
    a: BlockTridiagonal,
    tree: TreeFactor,
    delta: TailDelta,
    /// The zone springs the factor's tail holds (0 where a point is off).
    kappa: Vec<f64>,
    /// The zone's subgrade stiffness per metre, k_g + a1 c_g (k_g statically); a point's spring
    /// is its weight times it.
    kz: f64,
    /// Vehicle: lower Cholesky factor of its effective matrix, L_v⁻¹ e_w (n_v × n_w) and the
    /// wheels' vehicle part of G.
    lv: Mat<f64>,
    yvw: Mat<f64>,
    gvw: Vec<f64>,
}

/// The track (and the vehicle, when given) by finite elements, ready to step.
pub struct FeSystem {
    /// Track parameters.
    pub params: TrackParams,
    /// The chain's coefficients: the one-rail track or a part of the two-rail track.
    pub layers: Layers,
    /// The settlement.
    pub settlement: Settlement,
    /// The mesh.
    pub mesh: Mesh,
    /// The zone's contact points.
    pub zone: ZonePoints,
    /// The vehicle, when it is part of the system.
    pub vehicle: Option<VehicleParams>,
    /// The rail's running surface (its irregularity).
    pub surface: RailSurface,
    /// The state.
    pub state: SystemState,
    numerics: Numerics,
    contact_stiffness: f64,
    /// The wheel–rail contact law.
    spring: WheelSpring,
    rule: ZoneRule,
    nv: usize,
    nw: usize,
    m: BlockTridiagonal,
    c: BlockTridiagonal,
    k: BlockTridiagonal,
    gravity: Vec<f64>,
    /// M and C applied element by element for the right-hand side.
    inertia: MassDamping,
    mv: Vec<f64>,
    kv: Mat<f64>,
    cv: Mat<f64>,
    gv: Vec<f64>,
    factors: Vec<Effective>,
    statics: Option<Effective>,
    mass_factor: Option<TreeFactor>,
    /// The scratch of a solve and a step, sized once ([`Workspace`]).
    work: Workspace,
    /// A further static load on the unknowns (the start's moving-frame correction).
    pub(crate) extra_load: Option<Vec<f64>>,
}

/// Per-wheel data of a solve and the small dense interface problem.
struct WheelWork {
    elem: Vec<usize>,
    shape: Vec<[f64; 4]>,
    /// Series stiffness of the contact spring (Hertz's: its tangent at the iterate) and the
    /// rail's element interior, N/m.
    kappa: Vec<f64>,
    /// The wheel's offset e in the compression Δ = u − e (u the wheel's displacement less the
    /// rail's at the nodes): the irregularity η, less the wheel's displacement when prescribed, m.
    e: Vec<f64>,
    /// Compression of the last linearisation (Hertz), m.
    delta: Vec<f64>,
    /// Interior compliance of the rail under each wheel, m/N.
    interior: Vec<f64>,
    /// The rail's irregularity under each wheel, m.
    eta: Vec<f64>,
    u0: Vec<f64>,
    d: Vec<f64>,
    g: Vec<f64>,
    f: Vec<f64>,
    u: Vec<f64>,
    u_prev: Vec<f64>,
    active: Vec<bool>,
    new_active: Vec<bool>,
    h: Vec<f64>,
    rhs: Vec<f64>,
    idx: Vec<usize>,
}

impl WheelWork {
    fn new(nw: usize) -> Self {
        Self {
            elem: vec![0; nw],
            shape: vec![[0.0; 4]; nw],
            kappa: vec![0.0; nw],
            e: vec![0.0; nw],
            delta: vec![0.0; nw],
            interior: vec![0.0; nw],
            eta: vec![0.0; nw],
            u0: vec![0.0; nw],
            d: vec![0.0; nw],
            g: vec![0.0; nw * nw],
            f: vec![0.0; nw],
            u: vec![0.0; nw],
            u_prev: vec![0.0; nw],
            active: vec![true; nw],
            new_active: vec![true; nw],
            h: vec![0.0; nw * nw],
            rhs: vec![0.0; nw],
            idx: Vec::with_capacity(nw),
        }
    }
}

impl FeSystem {
    /// Assembles the track (and the vehicle, when given) with `nw` wheels.
    pub fn new(
        params: &TrackParams,
        settlement: &Settlement,
        vehicle: Option<VehicleParams>,
        numerics: &Numerics,
        nw: usize,
    ) -> Self {
        Self::new_part(params, settlement, vehicle, numerics, nw, Part::Symmetric)
    }

    /// Assembles `part` of the track (and the vehicle, when given) with `nw` wheels: the
    /// symmetric part is the one-rail track; the antisymmetric part takes `settlement` as the
    /// antisymmetric part of the settled surface.
    pub fn new_part(
        params: &TrackParams,
        settlement: &Settlement,
        vehicle: Option<VehicleParams>,
        numerics: &Numerics,
        nw: usize,
        part: Part,
    ) -> Self {
        let layers = Layers::new(params, part);
        if let Some(v) = &vehicle {
            assert_eq!(v.n_wheels(), nw, "a vehicle brings its own wheels");
        }
        let mesh = Mesh::new(params, numerics.elements_per_bay);
        let mut zone = ZonePoints::new(settlement, numerics.zone_spacing, &mesh);
        if part == Part::Antisymmetric {
            // A settlement the same under both edges has no antisymmetric part.
            zone.surface.fill(0.0);
        }
        let nodes = mesh.nodes();
        let Assembly {
            m,
            c,
            k,
            gravity,
            inertia,
        } = assemble(params, &layers, settlement, &mesh);
        let nv = vehicle
            .as_ref()
            .map_or(0, |v| vehicle::dof_per_car(v) * v.cars);
        let mut mv = vec![0.0; nv];
        let mut kv = Mat::zeros(nv, nv);
        let mut cv = Mat::zeros(nv, nv);
        let mut gv = vec![0.0; nv];
        if let Some(v) = &vehicle {
            vehicle::assemble(v, 0, &mut mv, kv.as_mut(), cv.as_mut(), &mut gv);
        }
        let rule = match settlement.pattern {
            Pattern::Contact => ZoneRule::Bilateral,
            Pattern::Gapped => ZoneRule::Off,
            Pattern::Partial => ZoneRule::Unilateral,
        };
        let nz = zone.x.len();
        let n = nv + nodes * B;
        Self {
            params: params.clone(),
            layers,
            settlement: settlement.clone(),
            numerics: numerics.clone(),
            contact_stiffness: params.contact_stiffness,
            spring: WheelSpring::new(
                params.contact_law,
                params.contact_stiffness,
                params.wheel_radius,
            ),
            rule,
            nv,
            nw,
            m,
            c,
            k,
            gravity,
            inertia,
            mv,
            kv,
            cv,
            gv,
            factors: Vec::new(),
            statics: None,
            mass_factor: None,
            state: SystemState::zeroed(n, nz, nw),
            work: Workspace::new(nodes, nz, nw, nv),
            extra_load: None,
            mesh,
            zone,
            vehicle,
            surface: RailSurface::smooth(),
        }
    }

    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.nw
    }

    /// Number of unknowns (vehicle and track, the track's six per node).
    pub fn n(&self) -> usize {
        self.nv + self.mesh.nodes() * B
    }

    /// The wheel–rail contact stiffness K_H, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        self.contact_stiffness
    }

    /// The wheel–rail contact law.
    pub fn spring(&self) -> &WheelSpring {
        &self.spring
    }

    /// Track length, m.
    pub fn length(&self) -> f64 {
        *self.mesh.x.last().expect("a mesh has nodes")
    }

    /// Stored matrix entries of the factor and the matrices a step reads.
    pub fn stored(&self) -> usize {
        let f = self
            .factors
            .first()
            .map_or(0, |f| f.tree.stored() + f.a.stored());
        f + self.m.stored() + self.c.stored()
    }

    /// The tail (zone) nodes of the factor: the elements that hold zone points.
    fn tail_nodes(&self) -> (usize, usize) {
        let nodes = self.mesh.nodes();
        match (self.zone.elem.first(), self.zone.elem.last()) {
            (Some(&a), Some(&b)) => (a, (b + 1).min(nodes - 1)),
            _ => (nodes / 2, nodes / 2),
        }
    }

    fn effective(&self, nm: Option<Newmark>) -> Result<Effective, SolveError> {
        let (t0, t1) = self.tail_nodes();
        let nodes = self.mesh.nodes();
        let p = &self.layers;
        let (a, kz) = match nm {
            Some(nm) => (
                BlockTridiagonal::combine(&[(1.0, &self.k), (nm.a0, &self.m), (nm.a1, &self.c)]),
                p.subgrade_k + nm.a1 * p.subgrade_c,
            ),
            None => (self.k.clone(), p.subgrade_k),
        };
        let mut tree = TreeFactor::new(nodes, t0, t1);
        let delta = TailDelta::zeros(t0, t1);
        tree.factor(&a, &delta)?;
        let (nv, nw) = (self.nv, self.nw);
        let mut lv = Mat::zeros(nv, nv);
        let mut yvw = Mat::zeros(nv, nw);
        let mut gvw = vec![0.0; nw * nw];
        if let (Some(nm), true) = (nm, nv > 0) {
            let av = nm.effective_dense(self.kv.as_ref(), self.cv.as_ref(), &self.mv);
            let llt = av
                .llt(Side::Lower)
                .map_err(|_| SolveError::NotPositiveDefinite)?;
            lv = llt.L().to_owned();
            let v = self.vehicle.as_ref().expect("a vehicle block");
            for w in 0..nw {
                for (i, c) in vehicle::wheel_terms(vehicle::wheel_dofs(v, w)) {
                    yvw[(i, w)] += c;
                }
            }
            solve_lower_triangular_in_place(lv.as_ref(), yvw.as_mut(), Par::Seq);
            for a in 0..nw {
                for b in 0..nw {
                    gvw[a * nw + b] = (0..nv).map(|i| yvw[(i, a)] * yvw[(i, b)]).sum();
                }
            }
        }
        let nz = self.zone.x.len();
        Ok(Effective {
            nm,
            a,
            tree,
            delta,
            kappa: vec![0.0; nz],
            kz,
            lv,
            yvw,
            gvw,
        })
    }

    fn factor_index(&mut self, dt: f64) -> Result<usize, SolveError> {
        if let Some(i) = self
            .factors
            .iter()
            .position(|f| f.nm.is_some_and(|nm| nm.dt == dt))
        {
            return Ok(i);
        }
        let nm = Newmark::new(dt, self.numerics.beta, self.numerics.gamma);
        let eff = self.effective(Some(nm))?;
        if self.factors.len() == FACTOR_CACHE {
            self.factors.remove(0);
        }
        self.factors.push(eff);
        Ok(self.factors.len() - 1)
    }

    /// Element, shapes and series stiffness of each wheel at `x`.
    /// The rail's shape functions in element `e` at ξ, without the deflection of a simply
    /// supported end (held at zero: a load there goes into the support).
    fn rail_shapes(&self, e: usize, xi: f64) -> [f64; 4] {
        let mut n = self.layers.rail().shapes(self.mesh.length(e), xi);
        if e == 0 {
            n[0] = 0.0;
        }
        if e + 2 == self.mesh.nodes() {
            n[2] = 0.0;
        }
        n
    }

    fn locate_wheels(&mut self, x: &[f64]) {
        let rail = self.layers.rail();
        let kh = self.contact_stiffness;
        for (w, &xw) in x.iter().enumerate() {
            let (e, xi) = self.mesh.locate(xw);
            let l = self.mesh.length(e);
            let c = rail.interior_compliance(l, xi);
            self.work.wheel.elem[w] = e;
            self.work.wheel.shape[w] = self.rail_shapes(e, xi);
            self.work.wheel.interior[w] = c;
            self.work.wheel.kappa[w] = if self.spring.is_linear() {
                1.0 / (1.0 / kh + c)
            } else {
                self.spring
                    .tangent(self.state.wheel_force[w], c, HERTZ_FLOOR)
            };
            self.work.wheel.eta[w] = self.surface.value(xw);
        }
    }

    /// Restores a state of the same shape; the contact sets seed the next iteration.
    pub fn restore(&mut self, state: &SystemState) -> bool {
        if !self.state.same_shape(state) {
            return false;
        }
        self.state.clone_from(state);
        self.surface.start_at(state.lead_in);
        self.work.history_dt = f64::NAN;
        true
    }

    /// Rail displacement at `x` interpolated from the nodes, m (without the interior deflection
    /// under a wheel's own load, see [`FeSystem::wheel_contact`]).
    pub fn rail_displacement(&self, x: f64) -> f64 {
        self.beam_value(x, Beam::Rail, &self.state.q)
    }

    /// Contact force of wheel `w` at (x, z) on the current rail and the running surface's
    /// displacement under it: F of the contact law for the compression z − u_r(x) − η(x), the
    /// law's spring in series with the rail's element interior (compliance c), and the surface
    /// there u_r + c F + η (so that F is the law's for z − surface).
    pub fn wheel_contact(&self, x: f64, z: f64) -> (f64, f64) {
        let c = self.interior_compliance(x);
        let u = self.rail_displacement(x) + self.surface.value(x);
        let f = self.spring.force(z - u, c);
        (f, u + c * f)
    }

    /// The rail's element-interior compliance under a wheel at `x`, m/N.
    pub fn interior_compliance(&self, x: f64) -> f64 {
        let (e, xi) = self.mesh.locate(x);
        self.layers
            .rail()
            .interior_compliance(self.mesh.length(e), xi)
    }

    /// ∂F/∂z of a wheel at (x, z) with the nodes held: the contact law's tangent in series with
    /// the rail's element interior at `x`, N/m (zero off the rail under Hertz's law).
    pub fn wheel_stiffness(&self, x: f64, z: f64) -> f64 {
        let c = self.interior_compliance(x);
        let (f, _) = self.wheel_contact(x, z);
        self.spring.tangent(f, c, 0.0)
    }

    /// The running surface under a wheel at `x` pressing with `load`, m: the nodes'
    /// interpolation, the element interior's deflection under the load and the irregularity.
    pub fn loaded_rail_displacement(&self, x: f64, load: f64) -> f64 {
        let c = self.interior_compliance(x);
        self.rail_displacement(x) + c * load + self.surface.value(x)
    }

    /// The running surface under wheel `w` at `x`, m: the rail with the interior deflection
    /// under the wheel's own load of the last solve, and the irregularity.
    pub fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64 {
        let c = self.interior_compliance(x);
        self.rail_displacement(x) + c * self.state.wheel_force[w] + self.surface.value(x)
    }

    /// Where `x` sits in the mesh, for [`FeSystem::field_at`].
    pub fn point(&self, x: f64) -> FePoint {
        let (e, xi) = self.mesh.locate(x);
        let l = self.mesh.length(e);
        FePoint {
            elem: e,
            shape: hermite::shapes(l, xi),
            rail_shape: self.layers.rail().shapes(l, xi),
            slab: self.slab_point(x),
        }
    }

    /// The slab element at `x` and its shapes; a point in a joint belongs to the nearer slab end.
    fn slab_point(&self, x: f64) -> (usize, [f64; 4]) {
        let p = &self.params;
        let i = ((x / p.slab_pitch()).floor().max(0.0) as usize).min(p.slabs - 1);
        let xs = x.clamp(p.slab_start(i), p.slab_start(i) + p.slab_length);
        let (mut e, mut xi) = self.mesh.locate(xs);
        // At the slab's end node the element to the right is the joint: take the one on the left.
        if self.mesh.element_slab[e] != Some(i) && e > 0 && self.mesh.element_slab[e - 1] == Some(i)
        {
            e -= 1;
            xi = 1.0;
        }
        (e, hermite::shapes(self.mesh.length(e), xi))
    }

    /// Value of a beam's field at the point `p` from the generalised vector `v`.
    pub fn field_at(&self, p: &FePoint, block: Beam, v: &[f64]) -> f64 {
        let t = &v[self.nv..];
        let (e, n, s) = match block {
            Beam::Rail => (p.elem, &p.rail_shape, Slot::RailW),
            Beam::Base => (p.elem, &p.shape, Slot::BaseW),
            Beam::Slab => (p.slab.0, &p.slab.1, Slot::SlabW),
        };
        let s = s as usize;
        let (a, b) = (node(t, e), node(t, e + 1));
        n[0] * a[s] + n[1] * a[s + 1] + n[2] * b[s] + n[3] * b[s + 1]
    }

    /// Value of a beam's field at `x` from the generalised vector `v`.
    pub fn beam_value(&self, x: f64, block: Beam, v: &[f64]) -> f64 {
        self.field_at(&self.point(x), block, v)
    }

    /// Base displacement at the zone points (into `out`), m.
    pub fn zone_displacements(&self, out: &mut [f64]) {
        let t = &self.state.q[self.nv..];
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.zone.value(j, t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Scenario;

    /// The element-by-element mass–damping product equals the assembled block product to
    /// round-off (1e-12 of the largest entry) on a seeded pseudo-random vector pair.
    #[test]
    fn element_operator_matches_the_blocks() {
        let s = Scenario::default();
        let sys = FeSystem::new(&s.track, &s.settlement, None, &s.numerics, 4);
        let n = sys.mesh.nodes() * B;
        let mut seed = 0x2545_F491_4F6C_DD1D_u64;
        let mut rand = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut x: Vec<f64> = (0..n).map(|_| rand()).collect();
        let mut w: Vec<f64> = (0..n).map(|_| rand()).collect();
        for &(i, k) in &sys.inertia.unused {
            x[i as usize * B + k as usize] = 0.0;
            w[i as usize * B + k as usize] = 0.0;
        }
        let mut blocks = vec![0.0; n];
        BlockTridiagonal::set_pair(&sys.gravity, &sys.m, &x, &sys.c, &w, &mut blocks);
        let mut ops = vec![0.0; n];
        sys.inertia.apply(&sys.gravity, &x, &w, &mut ops);
        let scale = blocks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!((ops[i] - blocks[i]).abs() < 1e-12 * scale, "entry {i}");
        }
    }
}
