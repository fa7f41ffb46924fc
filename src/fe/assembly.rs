//! The track's matrices on the mesh: mass, damping, stiffness and gravity load.
//!
//! Per element: the rail's, the slab's (where the element lies on a slab) and the base's
//! Hermite stiffness, consistent mass and consistent weight; the CA mortar as a consistent
//! spring–dashpot layer between slab and base; the subgrade outside the settlement zone as a
//! consistent Winkler layer over the part of each element outside it (four Gauss points per
//! part). Per fastener node: a spring and a dashpot between rail and slab. Slots a node does not
//! use (the rail's and base's deflection at the simply supported ends, the slab at nodes
//! without slab) carry a unit diagonal in M and K and nothing else.

use super::chain::{B, BlockTridiagonal, Slot};
use super::hermite;
use super::inertia::{self, MassDamping};
use super::mesh::Mesh;
use super::rail_beam::{RailBeam, Shear};
use crate::params::{GRAVITY, Settlement, TrackParams};

/// The coefficients of one chain of unknowns: the one-rail track, or the symmetric or the
/// antisymmetric part of the two-rail track (per rail: the full cross-section's halves).
///
/// The symmetric part is the one-rail track itself. In the antisymmetric part each slot holds a
/// beam's rotation θ as its edge displacement at the rail, φ = θ a (a half the rail spacing),
/// so that the fastener still couples u_a − φ; with the energy of the full section halved to one
/// rail, the slab's and the base's St Venant torsion G J θ'² becomes G J / (2 a²) φ'², their
/// polar mass I_p / (2 a²), and a layer k' across a width b, whose rotational stiffness is
/// k' b³ / 12, stiffens φ by k b² / (12 a²) with k = k' b / 2 the per-rail stiffness of today.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layers {
    /// Rail bending stiffness, N·m², and mass, kg/m.
    pub rail_ei: f64,
    pub rail_mass: f64,
    /// The rail's shear and rotary inertia (`None`: the Euler–Bernoulli rail).
    pub rail_shear: Option<Shear>,
    /// Slab bending and torsional stiffness, N·m², and mass, kg/m.
    pub slab_ei: f64,
    pub slab_gj: f64,
    pub slab_mass: f64,
    /// Base bending and torsional stiffness, N·m², and mass, kg/m.
    pub base_ei: f64,
    pub base_gj: f64,
    pub base_mass: f64,
    /// Mortar and subgrade stiffness, N/m², and damping, N·s/m², per metre.
    pub mortar_k: f64,
    pub mortar_c: f64,
    pub subgrade_k: f64,
    pub subgrade_c: f64,
    /// Whether gravity loads the chain (the antisymmetric part carries none).
    pub gravity: bool,
}

/// Which chain of unknowns a finite-element system is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The one-rail track, which is also the two-rail track's symmetric part.
    Symmetric,
    /// The two-rail track's antisymmetric part: the rails' u_a = (u_L − u_R)/2, the slab's and
    /// the base's roll as their edge displacement at the rails.
    Antisymmetric,
}

impl Layers {
    /// The rail's beam.
    pub fn rail(&self) -> RailBeam {
        RailBeam {
            ei: self.rail_ei,
            mass: self.rail_mass,
            shear: self.rail_shear,
        }
    }

    /// The coefficients of `part` of the track `p`.
    pub fn new(p: &TrackParams, part: Part) -> Self {
        match part {
            Part::Symmetric => Self {
                rail_ei: p.rail_ei,
                rail_mass: p.rail_mass,
                rail_shear: RailBeam::new(p).shear,
                slab_ei: p.slab_ei(),
                slab_gj: 0.0,
                slab_mass: p.slab_mass(),
                base_ei: p.base_ei(),
                base_gj: 0.0,
                base_mass: p.base_mass(),
                mortar_k: p.mortar_stiffness,
                mortar_c: p.mortar_damping,
                subgrade_k: p.subgrade_stiffness,
                subgrade_c: p.subgrade_damping,
                gravity: true,
            },
            Part::Antisymmetric => {
                let a = 0.5 * p.rail_spacing;
                let per_rail = 1.0 / (2.0 * a * a);
                // k b² / (12 a²) with b the full width, twice the width carried per rail.
                let mortar = (2.0 * p.slab_width).powi(2) / (12.0 * a * a);
                let subgrade = (2.0 * p.base_width).powi(2) / (12.0 * a * a);
                Self {
                    rail_ei: p.rail_ei,
                    rail_mass: p.rail_mass,
                    rail_shear: RailBeam::new(p).shear,
                    slab_ei: 0.0,
                    slab_gj: p.slab_gj() * per_rail,
                    slab_mass: p.slab_polar_mass() * per_rail,
                    base_ei: 0.0,
                    base_gj: p.base_gj() * per_rail,
                    base_mass: p.base_polar_mass() * per_rail,
                    mortar_k: p.mortar_stiffness * mortar,
                    mortar_c: p.mortar_damping * mortar,
                    subgrade_k: p.subgrade_stiffness * subgrade,
                    subgrade_c: p.subgrade_damping * subgrade,
                    gravity: false,
                }
            }
        }
    }
}

/// The assembled matrices of the track and its mass–damping operator.
pub(super) struct Assembly {
    pub(super) m: BlockTridiagonal,
    pub(super) c: BlockTridiagonal,
    pub(super) k: BlockTridiagonal,
    pub(super) gravity: Vec<f64>,
    pub(super) inertia: MassDamping,
}

/// Mass, damping, stiffness and gravity load of the chain `lay` of the track `p` on `mesh`.
pub(super) fn assemble(
    p: &TrackParams,
    lay: &Layers,
    settlement: &Settlement,
    mesh: &Mesh,
) -> Assembly {
    let nodes = mesh.nodes();
    let mut elements = Vec::with_capacity(nodes - 1);
    let mut m = BlockTridiagonal::zeros(nodes);
    let mut c = BlockTridiagonal::zeros(nodes);
    let mut k = BlockTridiagonal::zeros(nodes);
    let mut g = vec![0.0; nodes * B];
    let (rw, sw, hw) = (
        Slot::RailW as usize,
        Slot::SlabW as usize,
        Slot::BaseW as usize,
    );
    let zone = settlement.intervals();
    let (mr, mh, ms) = (lay.rail_mass, lay.base_mass, lay.slab_mass);
    let weight = if lay.gravity { GRAVITY } else { 0.0 };
    for e in 0..nodes - 1 {
        let l = mesh.length(e);
        let mut el = [[[0.0; 4]; 4]; 5];
        let rail = lay.rail();
        el[inertia::RAIL] = rail.mass(l);
        el[inertia::BASE] = hermite::mass(mh, l);
        let beam = |m: &mut BlockTridiagonal,
                    k: &mut BlockTridiagonal,
                    g: &mut [f64],
                    slot: usize,
                    ei: f64,
                    gj: f64,
                    mass: f64| {
            k.add_element(e, slot, slot, &hermite::stiffness(ei, l), 1.0);
            if gj != 0.0 {
                k.add_element(e, slot, slot, &hermite::torsion(gj, l), 1.0);
            }
            m.add_element(e, slot, slot, &hermite::mass(mass, l), 1.0);
            let f = hermite::load(mass * weight, l);
            g[e * B + slot] += f[0];
            g[e * B + slot + 1] += f[1];
            g[(e + 1) * B + slot] += f[2];
            g[(e + 1) * B + slot + 1] += f[3];
        };
        // The rail: its own element (Euler–Bernoulli or Timoshenko), the same consistent weight.
        k.add_element(e, rw, rw, &rail.stiffness(l), 1.0);
        m.add_element(e, rw, rw, &el[inertia::RAIL], 1.0);
        let f = hermite::load(mr * weight, l);
        g[e * B + rw] += f[0];
        g[e * B + rw + 1] += f[1];
        g[(e + 1) * B + rw] += f[2];
        g[(e + 1) * B + rw + 1] += f[3];
        beam(&mut m, &mut k, &mut g, hw, lay.base_ei, lay.base_gj, mh);
        if mesh.element_slab[e].is_some() {
            beam(&mut m, &mut k, &mut g, sw, lay.slab_ei, lay.slab_gj, ms);
            // Mortar: (w_s − w_h) over the element.
            let f = hermite::mass(1.0, l);
            el[inertia::SLAB] = hermite::mass(ms, l);
            el[inertia::MORTAR] = hermite::mass(lay.mortar_c, l);
            for (mat, modulus) in [(&mut k, lay.mortar_k), (&mut c, lay.mortar_c)] {
                mat.add_element(e, sw, sw, &f, modulus);
                mat.add_element(e, hw, hw, &f, modulus);
                mat.add_element(e, sw, hw, &f, -modulus);
                mat.add_element(e, hw, sw, &f, -modulus);
            }
        }
        // Subgrade outside the zone's intervals.
        let (xa, xb) = (mesh.x[e], mesh.x[e + 1]);
        for (a, b) in outside(xa, xb, &zone) {
            if b - a > 1e-12 {
                let part = hermite::winkler_part(1.0, l, (a - xa) / l, (b - xa) / l);
                k.add_element(e, hw, hw, &part, lay.subgrade_k);
                c.add_element(e, hw, hw, &part, lay.subgrade_c);
                for (row, prow) in el[inertia::SUBGRADE].iter_mut().zip(&part) {
                    for (v, pv) in row.iter_mut().zip(prow) {
                        *v += lay.subgrade_c * pv;
                    }
                }
            }
        }
        elements.push(el);
    }
    let mut unused_slots = Vec::new();
    for &i in &mesh.fastener_node {
        k.add_node_spring(i, rw, sw, p.fastener_stiffness);
        c.add_node_spring(i, rw, sw, p.fastener_damping);
    }
    // Unused slots: simply supported ends (deflection of rail and base), nodes without slab.
    for i in 0..nodes {
        let mut unused = Vec::new();
        if i == 0 || i == nodes - 1 {
            unused.push(rw);
            unused.push(hw);
        }
        if mesh.node_slab[i].is_none() {
            unused.push(sw);
            unused.push(sw + 1);
        }
        for s in unused {
            unused_slots.push((i as u32, s as u8));
            for mat in [&mut m, &mut c, &mut k] {
                for t in 0..B {
                    mat.diag[i][s][t] = 0.0;
                    mat.diag[i][t][s] = 0.0;
                    if i + 1 < nodes {
                        mat.upper[i][s][t] = 0.0;
                    }
                    if i > 0 {
                        mat.upper[i - 1][t][s] = 0.0;
                    }
                }
            }
            m.diag[i][s][s] = 1.0;
            k.diag[i][s][s] = 1.0;
            g[i * B + s] = 0.0;
        }
    }
    let fasteners = mesh.fastener_node.iter().map(|&i| i as u32).collect();
    let inertia = MassDamping::new(elements, fasteners, p.fastener_damping, unused_slots);
    Assembly {
        m,
        c,
        k,
        gravity: g,
        inertia,
    }
}

/// The parts of [a, b] outside every interval of `zone` (intervals may come in any order).
pub(crate) fn outside(a: f64, b: f64, zone: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut parts = vec![(a, b)];
    for &(z0, z1) in zone {
        if z1 <= z0 {
            continue;
        }
        parts = parts
            .into_iter()
            .flat_map(|(p0, p1)| {
                [(p0, p1.min(z0)), (p0.max(z1), p1)]
                    .into_iter()
                    .filter(|(c, d)| d > c)
            })
            .collect();
    }
    parts
}
