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

use super::FeSystem;
use super::assembly::outside;
use super::chain::{Slot, node};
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
    wheel_elem: Vec<usize>,
    wheel_xi: Vec<f64>,
    rec: Recovery,
}

/// What the recovery needs of the mesh beyond the system: the subgrade's unit Winkler matrix
/// of each element's part outside the zone and each element's zone points.
#[derive(Clone, Debug)]
struct Recovery {
    winkler: Vec<ElementMatrix>,
    zone_range: Vec<(usize, usize)>,
}

impl Recovery {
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
                m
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
        Self {
            winkler,
            zone_range,
        }
    }
}

fn mat_vec(m: &ElementMatrix, u: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (o, row) in out.iter_mut().zip(m) {
        *o = row.iter().zip(u).map(|(a, b)| a * b).sum();
    }
    out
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
        Self {
            x: sys.mesh.x.clone(),
            rail: vec![0.0; n],
            slab: vec![f64::NAN; n],
            base: vec![0.0; n],
            rail_wheel: vec![0.0; nw],
            fastener: vec![0.0; sys.mesh.fastener_node.len()],
            fastener_x: sys
                .mesh
                .fastener_node
                .iter()
                .map(|&i| sys.mesh.x[i])
                .collect(),
            mortar: vec![f64::NAN; n],
            supports: [[0.0; 2]; 2],
            subgrade: 0.0,
            mismatch: 0.0,
            wheel_elem: vec![0; nw],
            wheel_xi: vec![0.0; nw],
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
            wheel_elem: Vec::new(),
            wheel_xi: Vec::new(),
            rec: Recovery {
                winkler: Vec::new(),
                zone_range: Vec::new(),
            },
        }
    }
}

impl FeSystem {
    /// The internal forces of the current state with the wheels at `x` bearing the state's
    /// wheel forces (into `out`, sized by [`InternalForces::new`]; nothing allocates).
    pub fn internal_forces(&self, x: &[f64], out: &mut InternalForces) {
        let p = &self.params;
        let s = &self.state;
        let (q, v, a) = (&s.q[self.nv..], &s.v[self.nv..], &s.a[self.nv..]);
        for (w, &xw) in x.iter().enumerate() {
            let (e, xi) = self.mesh.locate(xw);
            out.wheel_elem[w] = e;
            out.wheel_xi[w] = xi;
        }
        let nodes = self.mesh.nodes();
        let get = |t: &[f64], e: usize, slot: Slot| {
            let s = slot as usize;
            let (i, j) = (node(t, e), node(t, e + 1));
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
        for e in 0..nodes - 1 {
            let l = self.mesh.length(e);
            let on_slab = self.mesh.element_slab[e].is_some();
            let (ur, us, uh) = (
                get(q, e, Slot::RailW),
                get(q, e, Slot::SlabW),
                get(q, e, Slot::BaseW),
            );
            let (vs, vh) = (get(v, e, Slot::SlabW), get(v, e, Slot::BaseW));
            let (ar, as_, ah) = (
                get(a, e, Slot::RailW),
                get(a, e, Slot::SlabW),
                get(a, e, Slot::BaseW),
            );
            // Rail: weight, inertia, the wheels in the element.
            let mut f = hermite::load(p.rail_mass * GRAVITY, l);
            let inertia = mat_vec(&rail.mass(l), &ar);
            for (fi, ii) in f.iter_mut().zip(&inertia) {
                *fi -= ii;
            }
            let mean = (f[0] + f[2]) / l;
            for w in 0..x.len() {
                if out.wheel_elem[w] == e {
                    let n = rail.shapes(l, out.wheel_xi[w]);
                    for (fi, ni) in f.iter_mut().zip(&n) {
                        *fi += s.wheel_force[w] * ni;
                    }
                }
            }
            let end = sub(mat_vec(&rail.stiffness(l), &ur), f);
            record(&mut out.rail, e, end[1], -end[3], e == 0);
            if e == 0 {
                supports[0][0] = -end[0];
            }
            if e + 2 == nodes {
                supports[0][1] = -end[2];
            }
            for w in 0..x.len() {
                if out.wheel_elem[w] == e {
                    let xi = out.wheel_xi[w];
                    let mut m =
                        end[1] * (1.0 - xi) - end[3] * xi + mean * 0.5 * xi * (1.0 - xi) * l * l;
                    for k in 0..x.len() {
                        if out.wheel_elem[k] == e {
                            m += s.wheel_force[k] * simply_supported(l, xi, out.wheel_xi[k]);
                        }
                    }
                    out.rail_wheel[w] = m;
                }
            }
            // Mortar on the slab's elements: k_sh ∫NNᵀ (w_s − w_h) + c_sh ∫NNᵀ (ẇ_s − ẇ_h).
            let mut mortar = [0.0; 4];
            if on_slab {
                let nn = hermite::mass(1.0, l);
                let du = mat_vec(&nn, &sub(us, uh));
                let dv = mat_vec(&nn, &sub(vs, vh));
                for k in 0..4 {
                    mortar[k] = p.mortar_stiffness * du[k] + p.mortar_damping * dv[k];
                }
                let mut f = hermite::load(p.slab_mass() * GRAVITY, l);
                let inertia = mat_vec(&hermite::mass(p.slab_mass(), l), &as_);
                for k in 0..4 {
                    f[k] -= inertia[k] + mortar[k];
                }
                let end = sub(mat_vec(&hermite::stiffness(p.slab_ei(), l), &us), f);
                record(&mut out.slab, e, end[1], -end[3], e == 0);
                for (i, k) in [(e, 0), (e + 1, 2)] {
                    out.mortar[i] = (p.mortar_stiffness * (us[k] - uh[k])
                        + p.mortar_damping * (vs[k] - vh[k]))
                        / p.slab_width;
                }
            }
            // Base: weight, inertia, the mortar, the subgrade outside the zone, the zone points.
            let mut f = hermite::load(p.base_mass() * GRAVITY, l);
            let inertia = mat_vec(&hermite::mass(p.base_mass(), l), &ah);
            let wu = mat_vec(&out.rec.winkler[e], &uh);
            let wv = mat_vec(&out.rec.winkler[e], &vh);
            for k in 0..4 {
                f[k] += mortar[k]
                    - inertia[k]
                    - p.subgrade_stiffness * wu[k]
                    - p.subgrade_damping * wv[k];
            }
            subgrade +=
                p.subgrade_stiffness * (wu[0] + wu[2]) + p.subgrade_damping * (wv[0] + wv[2]);
            let (j0, j1) = out.rec.zone_range[e];
            for j in j0..j1 {
                subgrade += s.zone_force[j];
                let n = &self.zone.shape[j];
                for (fi, ni) in f.iter_mut().zip(n) {
                    *fi -= s.zone_force[j] * ni;
                }
            }
            let end = sub(mat_vec(&hermite::stiffness(p.base_ei(), l), &uh), f);
            record(&mut out.base, e, end[1], -end[3], e == 0);
            if e == 0 {
                supports[1][0] = -end[0];
            }
            if e + 2 == nodes {
                supports[1][1] = -end[2];
            }
        }
        out.mismatch = mismatch;
        out.subgrade = subgrade;
        out.supports = supports;
        for (k, &i) in self.mesh.fastener_node.iter().enumerate() {
            let (qi, vi) = (node(q, i), node(v, i));
            let (r, sl) = (Slot::RailW as usize, Slot::SlabW as usize);
            out.fastener[k] =
                p.fastener_stiffness * (qi[r] - qi[sl]) + p.fastener_damping * (vi[r] - vi[sl]);
        }
    }
}
