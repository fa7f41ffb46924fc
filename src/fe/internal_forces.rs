//! The internal forces of the finite-element track, recovered from the solved fields.
//!
//! Each beam's bending moment is recovered from its elements' end forces, not from the
//! Hermite interpolant's curvature (which is linear per element and jumps at the nodes). For
//! an element of length l with nodal values u, velocities v and accelerations a the end
//! actions of the rest of the beam on it are
//!
//! ```text
//! p = K_b u − f,   f = ∫ N q dx + Σ P_k N(ξ_k)
//! ```
//!
//! with K_b the element's stiffness (the rail's own element, Euler–Bernoulli or Timoshenko:
//! its end actions are the element's equilibrium either way) and f the consistent load of everything that acts
//! along it: the weight m g, the inertia −m ü, the CA mortar's −k_sh (w_s − w_h) − c_sh
//! (ẇ_s − ẇ_h) on the slab (and its opposite on the base), the subgrade's −k_g w_h − c_g ẇ_h
//! outside the settlement zone, the zone points' forces and the wheels' loads as point loads.
//! With displacements positive downward and the sagging moment positive (M = −EI w″, the
//! bottom fibre in tension) the moment at the element's left end is p₂ and at its right end
//! −p₄. Where the equations of motion hold, the two elements at a node give the same moment
//! (no moment is applied at a node): the recovery is the solve's own equilibrium, it is exact
//! at the nodes for a beam loaded at its nodes and converges with the mesh otherwise
//! (`tests/structure.rs`). Inside an element the moment is the straight line between its end
//! moments plus the simply supported moment of the loads on it (the wheels' point loads and
//! the mean of the distributed load): that is the rail's moment under a wheel.
//!
//! Fastener forces are the pad's law K_rs (w_r − w_s) + C_rs (ẇ_r − ẇ_s) at the fastener
//! nodes (compression positive), the mortar pressure k_sh (w_s − w_h) + c_sh (ẇ_s − ẇ_h)
//! over the slab's width at the slab nodes (compression positive, the layers bonded).
//!
//! The same recovery serves either part of the two-rail track ([`super::Layers`]): the
//! symmetric part is the one-rail track; in the antisymmetric part the slab and the base do
//! not bend but twist, their unknown the roll as an edge displacement φ = θ a, and the
//! element's end actions are then the torsion's: N = −p₁ at the left end and p₃ at the right,
//! N = G J/(2 a²) φ′ per rail, the full section's torque G J θ′ = 2 a N
//! ([`InternalForces::slab_torque`]).

use super::FeSystem;
use super::assembly::Layers;
use super::assembly::outside;
use super::chain::{Slot, Vec6, nodes, vectorized};
use super::hermite::{self, ElementMatrix};
use crate::params::GRAVITY;

/// The internal forces of the track at one instant, per node (see the module docs).
#[derive(Clone, Debug)]
pub struct InternalForces {
    /// Node positions, m.
    pub x: Vec<f64>,
    /// Rail bending moment at each node, N·m (sagging positive).
    pub rail: Vec<f64>,
    /// Slab bending moment at each node, N·m (NaN at nodes without slab).
    pub slab: Vec<f64>,
    /// Base bending moment at each node, N·m.
    pub base: Vec<f64>,
    /// Rail bending moment under each wheel, N·m.
    pub rail_wheel: Vec<f64>,
    /// Fastener forces, N (compression positive), fastener by fastener.
    pub fastener: Vec<f64>,
    /// Positions of the fasteners, m.
    pub fastener_x: Vec<f64>,
    /// CA mortar pressure at each node, Pa (compression positive; NaN at nodes without slab).
    pub mortar: Vec<f64>,
    /// The reactions of the rail's and the base's end supports (left, right), N (upward
    /// positive).
    pub supports: [[f64; 2]; 2],
    /// The subgrade's total reaction on the base (outside the zone and at the zone points), N.
    pub subgrade: f64,
    /// Largest difference of the moments the two elements at a node give, N·m: the
    /// recovery's equilibrium residual.
    pub mismatch: f64,
    /// The slab's torsion N at each element's ends (element e's left end at 2e, its right end
    /// at 2e + 1; NaN off the slabs), N per rail of the antisymmetric part (the full
    /// section's torque is 2 a N); empty where the slab does not twist (one rail, the
    /// symmetric part). Each end is the element's own: at a fastener the torsion jumps by the
    /// fastener's roll force.
    pub slab_torque: Vec<f64>,
    /// The base's torsion N at each element's ends, as `slab_torque`.
    pub base_torque: Vec<f64>,
    wheel_elem: Vec<usize>,
    wheel_xi: Vec<f64>,
    /// Whether an element carries a wheel (false again after each recovery).
    wheeled: Vec<bool>,
    rec: Recovery,
}

/// What the recovery needs of the mesh beyond the system: the subgrade's unit Winkler matrix
/// of each element's part outside the zone, each element's zone points, and the beams'
/// element matrices and loads, formed once per distinct element length.
#[derive(Clone, Debug)]
struct Recovery {
    winkler: Vec<ElementMatrix>,
    zone_range: Vec<(usize, usize)>,
    /// Index into `table` of each element.
    kind: Vec<usize>,
    table: Vec<Element>,
    /// The beams' properties `table` was formed with ([`Recovery::key`]).
    key: [f64; 11],
}

/// The matrices and loads of the beams on one element length, each matrix transposed (see
/// [`mat_vec`]): the same values [`hermite`] gives, formed once rather than per element and
/// instant.
#[derive(Clone, Debug)]
struct Element {
    l: f64,
    rail_k: ElementMatrix,
    rail_m: ElementMatrix,
    rail_f: [f64; 4],
    nn: ElementMatrix,
    slab_k: ElementMatrix,
    slab_m: ElementMatrix,
    slab_f: [f64; 4],
    base_k: ElementMatrix,
    base_m: ElementMatrix,
    base_f: [f64; 4],
    /// Rows 1 and 3 of two of the matrices above side by side, for an element away from the
    /// beams' ends and the wheels ([`packed_odd`]): the rail's stiffness and mass, the mortar's
    /// ∫NNᵀ twice (displacements, velocities), the slab's and the base's stiffness and mass.
    rail_odd: ElementMatrix,
    nn_odd: ElementMatrix,
    slab_odd: ElementMatrix,
    base_odd: ElementMatrix,
}

fn transpose(m: ElementMatrix) -> ElementMatrix {
    let mut t = [[0.0; 4]; 4];
    for (i, row) in m.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            t[j][i] = v;
        }
    }
    t
}

/// A beam's element stiffness: bending EI ∫ N″N″ᵀ, and the torsion GJ ∫ N′N′ᵀ where it twists.
fn beam_stiffness(ei: f64, gj: f64, l: f64) -> ElementMatrix {
    let mut k = hermite::stiffness(ei, l);
    if gj != 0.0 {
        let t = hermite::torsion(gj, l);
        for (row, trow) in k.iter_mut().zip(&t) {
            for (v, tv) in row.iter_mut().zip(trow) {
                *v += tv;
            }
        }
    }
    k
}

/// The columns of rows 1 and 3 of the matrices whose transposes are `a` and `b`, side by side:
/// column j is (A₁ⱼ, A₃ⱼ, B₁ⱼ, B₃ⱼ).
fn odd_rows(a: &ElementMatrix, b: &ElementMatrix) -> ElementMatrix {
    std::array::from_fn(|j| [a[j][1], a[j][3], b[j][1], b[j][3]])
}

impl Element {
    fn new(lay: &Layers, l: f64) -> Self {
        let rail = lay.rail();
        let g = if lay.gravity { GRAVITY } else { 0.0 };
        let rail_k = transpose(rail.stiffness(l));
        let rail_m = transpose(rail.mass(l));
        let nn = transpose(hermite::mass(1.0, l));
        let slab_k = transpose(beam_stiffness(lay.slab_ei, lay.slab_gj, l));
        let slab_m = transpose(hermite::mass(lay.slab_mass, l));
        let base_k = transpose(beam_stiffness(lay.base_ei, lay.base_gj, l));
        let base_m = transpose(hermite::mass(lay.base_mass, l));
        Self {
            l,
            rail_odd: odd_rows(&rail_k, &rail_m),
            nn_odd: odd_rows(&nn, &nn),
            slab_odd: odd_rows(&slab_k, &slab_m),
            base_odd: odd_rows(&base_k, &base_m),
            rail_k,
            rail_m,
            rail_f: hermite::load(lay.rail_mass * g, l),
            nn,
            slab_k,
            slab_m,
            slab_f: hermite::load(lay.slab_mass * g, l),
            base_k,
            base_m,
            base_f: hermite::load(lay.base_mass * g, l),
        }
    }
}

impl Recovery {
    fn key(lay: &Layers) -> [f64; 11] {
        let shear = lay.rail_shear.map_or([f64::NAN; 2], |s| [s.kga, s.rho_i]);
        [
            lay.rail_ei,
            lay.rail_mass,
            shear[0],
            shear[1],
            lay.slab_ei,
            lay.slab_gj,
            lay.slab_mass,
            lay.base_ei,
            lay.base_gj,
            lay.base_mass,
            f64::from(u8::from(lay.gravity)),
        ]
    }

    /// Forms the table again if the beams' properties changed since (in place: the lengths
    /// are the mesh's).
    fn refresh(&mut self, lay: &Layers) {
        let key = Self::key(lay);
        if key
            .iter()
            .zip(&self.key)
            .any(|(a, b)| a.to_bits() != b.to_bits())
        {
            for el in &mut self.table {
                *el = Element::new(lay, el.l);
            }
            self.key = key;
        }
    }

    fn new(sys: &FeSystem) -> Self {
        let mesh = &sys.mesh;
        let zone = sys.settlement.intervals();
        let ne = mesh.nodes() - 1;
        let winkler = (0..ne)
            .map(|e| {
                let (xa, xb) = (mesh.x[e], mesh.x[e + 1]);
                let l = xb - xa;
                let mut m = [[0.0; 4]; 4];
                for (a, b) in outside(xa, xb, &zone) {
                    if b - a > 1e-12 {
                        let part = hermite::winkler_part(1.0, l, (a - xa) / l, (b - xa) / l);
                        for (row, prow) in m.iter_mut().zip(&part) {
                            for (v, p) in row.iter_mut().zip(prow) {
                                *v += p;
                            }
                        }
                    }
                }
                transpose(m)
            })
            .collect();
        let mut zone_range = vec![(0, 0); ne];
        let el = &sys.zone.elem;
        let mut j = 0;
        for (e, r) in zone_range.iter_mut().enumerate() {
            let start = j;
            while j < el.len() && el[j] == e {
                j += 1;
            }
            *r = (start, j);
        }
        debug_assert_eq!(j, el.len(), "the zone's points are in increasing x");
        let mut table: Vec<Element> = Vec::new();
        let kind = (0..ne)
            .map(|e| {
                let l = mesh.length(e);
                match table.iter().position(|t| t.l.to_bits() == l.to_bits()) {
                    Some(k) => k,
                    None => {
                        table.push(Element::new(&sys.layers, l));
                        table.len() - 1
                    }
                }
            })
            .collect();
        Self {
            winkler,
            zone_range,
            kind,
            table,
            key: Self::key(&sys.layers),
        }
    }
}

/// M u from the transpose `t` of M, column by column: out_i = Σ_j M_ij u_j summed in j's
/// order, as a row-by-row sum gives it, in a form the vector units take four rows at a time.
#[inline(always)]
fn mat_vec(t: &ElementMatrix, u: &[f64; 4]) -> [f64; 4] {
    // Written out (the iterator form left the compiler a loop to run): the same sums in the
    // same order.
    std::array::from_fn(|i| {
        let mut o = t[0][i] * u[0];
        o += t[1][i] * u[1];
        o += t[2][i] * u[2];
        o += t[3][i] * u[3];
        o
    })
}

/// Rows 1 and 3 of M u ([`mat_vec`], each summed in the same order; rows 0 and 2 left 0):
/// the end actions that are the moments, all an element needs away from the beam's ends and
/// the wheels.
#[inline(always)]
fn mat_vec_odd(t: &ElementMatrix, u: &[f64; 4]) -> [f64; 4] {
    let mut o1 = t[0][1] * u[0];
    o1 += t[1][1] * u[1];
    o1 += t[2][1] * u[2];
    o1 += t[3][1] * u[3];
    let mut o3 = t[0][3] * u[0];
    o3 += t[1][3] * u[1];
    o3 += t[2][3] * u[2];
    o3 += t[3][3] * u[3];
    [0.0, o1, 0.0, o3]
}

/// Rows 1 and 3 of A a and of B b at once from [`odd_rows`]`(Aᵀ, Bᵀ)`: (Σⱼ A₁ⱼ aⱼ, Σⱼ A₃ⱼ aⱼ,
/// Σⱼ B₁ⱼ bⱼ, Σⱼ B₃ⱼ bⱼ), each summed in j's order as [`mat_vec`] sums it, four lanes at a time.
#[inline(always)]
fn packed_odd(cols: &ElementMatrix, a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    let lanes = |j: usize| [a[j], a[j], b[j], b[j]];
    let (u0, u1, u2, u3) = (lanes(0), lanes(1), lanes(2), lanes(3));
    std::array::from_fn(|i| {
        let mut o = cols[0][i] * u0[i];
        o += cols[1][i] * u1[i];
        o += cols[2][i] * u2[i];
        o += cols[3][i] * u3[i];
        o
    })
}

/// The simply supported moment at ξ of a unit load at ξ_p on an element of length `l`, m.
fn simply_supported(l: f64, xi: f64, xi_p: f64) -> f64 {
    if xi <= xi_p {
        xi * (1.0 - xi_p) * l
    } else {
        xi_p * (1.0 - xi) * l
    }
}

impl InternalForces {
    /// Workspaces for `sys` with `nw` wheels.
    pub fn new(sys: &FeSystem) -> Self {
        let n = sys.mesh.nodes();
        let nw = sys.n_wheels();
        let ends = |gj: f64| vec![f64::NAN; if gj != 0.0 { 2 * (n - 1) } else { 0 }];
        Self {
            x: sys.mesh.x.clone(),
            rail: vec![0.0; n],
            slab: vec![f64::NAN; n],
            base: vec![0.0; n],
            rail_wheel: vec![0.0; nw],
            fastener: vec![0.0; sys.mesh.fastener_node.len()],
            fastener_x: sys.mesh.fastener_x(),
            mortar: vec![f64::NAN; n],
            supports: [[0.0; 2]; 2],
            subgrade: 0.0,
            mismatch: 0.0,
            slab_torque: ends(sys.layers.slab_gj),
            base_torque: ends(sys.layers.base_gj),
            wheel_elem: vec![0; nw],
            wheel_xi: vec![0.0; nw],
            wheeled: vec![false; n - 1],
            rec: Recovery::new(sys),
        }
    }
}

impl InternalForces {
    /// Workspaces for a track read at the points `x` (increasing) with its fasteners at
    /// `fastener_x` and `nw` wheels, without the finite elements' recovery: the modal track's
    /// ([`crate::modal::ModalSystem::internal_forces`]), whose `supports`, `subgrade` and
    /// `mismatch` are NaN.
    pub(crate) fn on_points(x: Vec<f64>, fastener_x: Vec<f64>, nw: usize) -> Self {
        let n = x.len();
        Self {
            x,
            rail: vec![0.0; n],
            slab: vec![f64::NAN; n],
            base: vec![0.0; n],
            rail_wheel: vec![0.0; nw],
            fastener: vec![0.0; fastener_x.len()],
            fastener_x,
            mortar: vec![f64::NAN; n],
            supports: [[f64::NAN; 2]; 2],
            subgrade: f64::NAN,
            mismatch: f64::NAN,
            slab_torque: Vec::new(),
            base_torque: Vec::new(),
            wheel_elem: Vec::new(),
            wheel_xi: Vec::new(),
            wheeled: Vec::new(),
            rec: Recovery {
                winkler: Vec::new(),
                zone_range: Vec::new(),
                kind: Vec::new(),
                table: Vec::new(),
                key: [f64::NAN; 11],
            },
        }
    }
}

impl FeSystem {
    /// The internal forces of the current state with the wheels at `x` bearing the state's
    /// wheel forces (into `out`, sized by [`InternalForces::new`]; nothing allocates).
    pub fn internal_forces(&self, x: &[f64], out: &mut InternalForces) {
        self.internal_forces_under(x, &self.state.wheel_force, out);
    }

    /// The internal forces of the current state with the wheels at `x` bearing `forces` (N,
    /// this chain's share of each wheel's force: the two-rail track's parts carry halves).
    pub(crate) fn internal_forces_under(
        &self,
        x: &[f64],
        forces: &[f64],
        out: &mut InternalForces,
    ) {
        assert_eq!(x.len(), forces.len(), "one force per wheel");
        out.rec.refresh(&self.layers);
        vectorized(
            #[inline(always)]
            || self.recover(x, forces, out),
        );
    }

    #[inline(always)]
    fn recover(&self, x: &[f64], forces: &[f64], out: &mut InternalForces) {
        let p = &self.params;
        let lay = &self.layers;
        let (slab_bends, base_bends) = (lay.slab_ei != 0.0, lay.base_ei != 0.0);
        let s = &self.state;
        let (q, v, a) = (&s.q[self.nv..], &s.v[self.nv..], &s.a[self.nv..]);
        for (w, &xw) in x.iter().enumerate() {
            let (e, xi) = self.mesh.locate(xw);
            out.wheel_elem[w] = e;
            out.wheel_xi[w] = xi;
            out.wheeled[e] = true;
        }
        let n_nodes = self.mesh.nodes();
        let (qn, vn, an) = (nodes(q), nodes(v), nodes(a));
        assert!(qn.len() == n_nodes && vn.len() == n_nodes && an.len() == n_nodes);
        let get = |t: &[Vec6], e: usize, slot: Slot| {
            let s = slot as usize;
            let (i, j) = (&t[e], &t[e + 1]);
            [i[s], i[s + 1], j[s], j[s + 1]]
        };
        let sub = |x: [f64; 4], y: [f64; 4]| [x[0] - y[0], x[1] - y[1], x[2] - y[2], x[3] - y[3]];
        out.mismatch = 0.0;
        out.slab.fill(f64::NAN);
        out.mortar.fill(f64::NAN);
        let mut mismatch = 0.0f64;
        let mut subgrade = 0.0;
        let mut supports = [[0.0; 2]; 2];
        let mut record = |m: &mut [f64], e: usize, left: f64, right: f64, first: bool| {
            if first || m[e].is_nan() {
                m[e] = left;
            } else {
                mismatch = mismatch.max((m[e] - left).abs());
            }
            m[e + 1] = right;
        };
        let rail = self.layers.rail();
        // A part whose slab or base twists needs the torsion's end actions (0 and 2) everywhere.
        let twists = !out.slab_torque.is_empty() || !out.base_torque.is_empty();
        for e in 0..n_nodes - 1 {
            let c = &out.rec.table[out.rec.kind[e]];
            let l = c.l;
            let on_slab = self.mesh.element_slab[e].is_some();
            let (ur, us, uh) = (
                get(qn, e, Slot::RailW),
                get(qn, e, Slot::SlabW),
                get(qn, e, Slot::BaseW),
            );
            let (vs, vh) = (get(vn, e, Slot::SlabW), get(vn, e, Slot::BaseW));
            let (ar, as_, ah) = (
                get(an, e, Slot::RailW),
                get(an, e, Slot::SlabW),
                get(an, e, Slot::BaseW),
            );
            let wheeled = out.wheeled[e];
            // The end actions 0 and 2 (shear forces) count only at the beam's ends (the
            // supports), under a wheel (the mean load) and in a part that twists (the torques);
            // elsewhere the moments need rows 1 and 3 alone, computed as the full product
            // computes them.
            let full = wheeled || e == 0 || e + 2 == n_nodes || twists;
            if !full && on_slab {
                // The same operations as below on rows 1 and 3 alone, two products at a time.
                let rail_end = packed_odd(&c.rail_odd, &ur, &ar);
                let f = [c.rail_f[1] - rail_end[2], c.rail_f[3] - rail_end[3]];
                record(
                    &mut out.rail,
                    e,
                    rail_end[0] - f[0],
                    -(rail_end[1] - f[1]),
                    false,
                );
                let d = packed_odd(&c.nn_odd, &sub(us, uh), &sub(vs, vh));
                let mortar = [
                    lay.mortar_k * d[0] + lay.mortar_c * d[2],
                    lay.mortar_k * d[1] + lay.mortar_c * d[3],
                ];
                let slab_end = packed_odd(&c.slab_odd, &us, &as_);
                let f = [
                    c.slab_f[1] - (slab_end[2] + mortar[0]),
                    c.slab_f[3] - (slab_end[3] + mortar[1]),
                ];
                if slab_bends {
                    record(
                        &mut out.slab,
                        e,
                        slab_end[0] - f[0],
                        -(slab_end[1] - f[1]),
                        false,
                    );
                }
                for (i, k) in [(e, 0), (e + 1, 2)] {
                    out.mortar[i] = (lay.mortar_k * (us[k] - uh[k])
                        + lay.mortar_c * (vs[k] - vh[k]))
                        / p.slab_width;
                }
                let base_end = packed_odd(&c.base_odd, &uh, &ah);
                let wu = mat_vec(&out.rec.winkler[e], &uh);
                let wv = mat_vec(&out.rec.winkler[e], &vh);
                let mut f = [
                    c.base_f[1]
                        + (mortar[0]
                            - base_end[2]
                            - lay.subgrade_k * wu[1]
                            - lay.subgrade_c * wv[1]),
                    c.base_f[3]
                        + (mortar[1]
                            - base_end[3]
                            - lay.subgrade_k * wu[3]
                            - lay.subgrade_c * wv[3]),
                ];
                subgrade += lay.subgrade_k * (wu[0] + wu[2]) + lay.subgrade_c * (wv[0] + wv[2]);
                let (j0, j1) = out.rec.zone_range[e];
                for j in j0..j1 {
                    subgrade += s.zone_force[j];
                    let n = &self.zone.shape[j];
                    f[0] -= s.zone_force[j] * n[1];
                    f[1] -= s.zone_force[j] * n[3];
                }
                if base_bends {
                    record(
                        &mut out.base,
                        e,
                        base_end[0] - f[0],
                        -(base_end[1] - f[1]),
                        false,
                    );
                } else {
                    out.base[e] = f64::NAN;
                    out.base[e + 1] = f64::NAN;
                }
                continue;
            }
            let mv = |t: &ElementMatrix, u: &[f64; 4]| {
                if full {
                    mat_vec(t, u)
                } else {
                    mat_vec_odd(t, u)
                }
            };
            // Rail: weight, inertia, the wheels in the element.
            let mut f = c.rail_f;
            let inertia = mv(&c.rail_m, &ar);
            for (fi, ii) in f.iter_mut().zip(&inertia) {
                *fi -= ii;
            }
            let mean = (f[0] + f[2]) / l;
            for w in (0..x.len()).filter(|_| wheeled) {
                if out.wheel_elem[w] == e {
                    let n = rail.shapes(l, out.wheel_xi[w]);
                    for (fi, ni) in f.iter_mut().zip(&n) {
                        *fi += forces[w] * ni;
                    }
                }
            }
            let end = sub(mv(&c.rail_k, &ur), f);
            record(&mut out.rail, e, end[1], -end[3], e == 0);
            if e == 0 {
                supports[0][0] = -end[0];
            }
            if e + 2 == n_nodes {
                supports[0][1] = -end[2];
            }
            for w in (0..x.len()).filter(|_| wheeled) {
                if out.wheel_elem[w] == e {
                    let xi = out.wheel_xi[w];
                    let mut m =
                        end[1] * (1.0 - xi) - end[3] * xi + mean * 0.5 * xi * (1.0 - xi) * l * l;
                    for k in 0..x.len() {
                        if out.wheel_elem[k] == e {
                            m += forces[k] * simply_supported(l, xi, out.wheel_xi[k]);
                        }
                    }
                    out.rail_wheel[w] = m;
                }
            }
            // Mortar on the slab's elements: k_sh ∫NNᵀ (w_s − w_h) + c_sh ∫NNᵀ (ẇ_s − ẇ_h).
            let mut mortar = [0.0; 4];
            if on_slab {
                let du = mv(&c.nn, &sub(us, uh));
                let dv = mv(&c.nn, &sub(vs, vh));
                for k in 0..4 {
                    mortar[k] = lay.mortar_k * du[k] + lay.mortar_c * dv[k];
                }
                let mut f = c.slab_f;
                let inertia = mv(&c.slab_m, &as_);
                for k in 0..4 {
                    f[k] -= inertia[k] + mortar[k];
                }
                let end = sub(mv(&c.slab_k, &us), f);
                if slab_bends {
                    record(&mut out.slab, e, end[1], -end[3], e == 0);
                }
                if !out.slab_torque.is_empty() {
                    out.slab_torque[2 * e] = -end[0];
                    out.slab_torque[2 * e + 1] = end[2];
                }
                for (i, k) in [(e, 0), (e + 1, 2)] {
                    out.mortar[i] = (lay.mortar_k * (us[k] - uh[k])
                        + lay.mortar_c * (vs[k] - vh[k]))
                        / p.slab_width;
                }
            } else if !out.slab_torque.is_empty() {
                out.slab_torque[2 * e] = f64::NAN;
                out.slab_torque[2 * e + 1] = f64::NAN;
            }
            // Base: weight, inertia, the mortar, the subgrade outside the zone, the zone points.
            let mut f = c.base_f;
            let inertia = mv(&c.base_m, &ah);
            let wu = mat_vec(&out.rec.winkler[e], &uh);
            let wv = mat_vec(&out.rec.winkler[e], &vh);
            for k in 0..4 {
                f[k] += mortar[k] - inertia[k] - lay.subgrade_k * wu[k] - lay.subgrade_c * wv[k];
            }
            subgrade += lay.subgrade_k * (wu[0] + wu[2]) + lay.subgrade_c * (wv[0] + wv[2]);
            let (j0, j1) = out.rec.zone_range[e];
            for j in j0..j1 {
                subgrade += s.zone_force[j];
                let n = &self.zone.shape[j];
                for (fi, ni) in f.iter_mut().zip(n) {
                    *fi -= s.zone_force[j] * ni;
                }
            }
            let end = sub(mv(&c.base_k, &uh), f);
            if base_bends {
                record(&mut out.base, e, end[1], -end[3], e == 0);
            } else {
                out.base[e] = f64::NAN;
                out.base[e + 1] = f64::NAN;
            }
            if !out.base_torque.is_empty() {
                out.base_torque[2 * e] = -end[0];
                out.base_torque[2 * e + 1] = end[2];
            }
            if e == 0 {
                supports[1][0] = -end[0];
            }
            if e + 2 == n_nodes {
                supports[1][1] = -end[2];
            }
        }
        for &e in &out.wheel_elem {
            out.wheeled[e] = false;
        }
        out.mismatch = mismatch;
        out.subgrade = subgrade;
        out.supports = supports;
        for (k, &i) in self.mesh.fastener_node.iter().enumerate() {
            let (qi, vi) = (&qn[i], &vn[i]);
            let (r, sl) = (Slot::RailW as usize, Slot::SlabW as usize);
            out.fastener[k] =
                p.fastener_stiffness * (qi[r] - qi[sl]) + p.fastener_damping * (vi[r] - vi[sl]);
        }
    }
}
