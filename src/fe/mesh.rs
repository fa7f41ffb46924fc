//! The finite-element mesh of the track: one chain of nodes shared by rail, slabs and base.
//!
//! Nodes sit at both track ends, at every slab end and at every fastener, so that fasteners
//! join a rail node to a slab node and each slab ends on nodes of its own; intervals longer
//! than the fastener spacing over `elements_per_bay` are split evenly. With the CRTS I defaults
//! (eight fasteners 0.629 m apart on each 4.962 m slab, 0.07 m joints, two elements per bay)
//! that gives 17 elements per 5.032 m slab pitch: 14 of 0.3145 m between the fasteners, two of
//! 0.2795 m from the outer fasteners to the slab ends and the 0.07 m joint.

use crate::params::TrackParams;

/// Nodes closer than this are one node, m.
const MERGE: f64 = 1e-9;

/// The mesh.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Node positions, m, increasing.
    pub x: Vec<f64>,
    /// The slab whose unknowns each node carries, if any.
    pub node_slab: Vec<Option<usize>>,
    /// The slab each element (nodes e, e + 1) belongs to, if any.
    pub element_slab: Vec<Option<usize>>,
    /// The node of each fastener (slab by slab).
    pub fastener_node: Vec<usize>,
}

impl Mesh {
    /// The position of each fastener (slab by slab), m.
    pub fn fastener_x(&self) -> Vec<f64> {
        self.fastener_node.iter().map(|&i| self.x[i]).collect()
    }

    /// The mesh of a track with `elements_per_bay` elements between neighbouring fasteners.
    pub fn new(p: &TrackParams, elements_per_bay: usize) -> Self {
        let length = p.length();
        let mut fixed = vec![0.0, length];
        for s in 0..p.slabs {
            fixed.push(p.slab_start(s));
            fixed.push(p.slab_start(s) + p.slab_length);
            for f in 0..p.fasteners_per_slab {
                fixed.push(p.fastener_x(s, f));
            }
        }
        fixed.sort_by(f64::total_cmp);
        fixed.dedup_by(|a, b| (*a - *b).abs() < MERGE);
        let h = p.fastener_spacing / elements_per_bay.max(1) as f64;
        let mut x = vec![fixed[0]];
        for pair in fixed.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let parts = ((b - a) / h - 1e-9).ceil().max(1.0) as usize;
            for k in 1..=parts {
                x.push(if k == parts {
                    b
                } else {
                    a + (b - a) * k as f64 / parts as f64
                });
            }
        }
        let slab_of = |xi: f64| {
            let i = ((xi / p.slab_pitch()).floor().max(0.0) as usize).min(p.slabs - 1);
            // The node just below the next slab's start belongs to slab i only if on it.
            let on = |s: usize| {
                let x0 = p.slab_start(s);
                xi >= x0 - MERGE && xi <= x0 + p.slab_length + MERGE
            };
            if on(i) {
                Some(i)
            } else if i + 1 < p.slabs && on(i + 1) {
                Some(i + 1)
            } else {
                None
            }
        };
        let node_slab: Vec<Option<usize>> = x.iter().map(|&xi| slab_of(xi)).collect();
        let element_slab = node_slab
            .windows(2)
            .map(|w| if w[0] == w[1] { w[0] } else { None })
            .collect();
        let fastener_node = (0..p.slabs)
            .flat_map(|s| (0..p.fasteners_per_slab).map(move |f| (s, f)))
            .map(|(s, f)| nearest(&x, p.fastener_x(s, f)))
            .collect();
        Self {
            x,
            node_slab,
            element_slab,
            fastener_node,
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.x.len()
    }

    /// The element containing `x` and the local coordinate ξ ∈ [0, 1] there (a point on a node
    /// belongs to the element on its right, the last node to the last element).
    pub fn locate(&self, x: f64) -> (usize, f64) {
        let n = self.x.len();
        let e = match self.x.binary_search_by(|p| p.total_cmp(&x)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i.clamp(1, n - 1) - 1,
        };
        let l = self.x[e + 1] - self.x[e];
        (e, ((x - self.x[e]) / l).clamp(0.0, 1.0))
    }

    /// Length of element `e`, m.
    pub fn length(&self, e: usize) -> f64 {
        self.x[e + 1] - self.x[e]
    }
}

fn nearest(x: &[f64], v: f64) -> usize {
    let i = x.partition_point(|&p| p < v);
    if i == 0 {
        0
    } else if i == x.len() || (v - x[i - 1]) < (x[i] - v) {
        i - 1
    } else {
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::hermite;
    use faer::{Mat, Side};

    /// The default track: 17 elements per slab pitch, every fastener on a node of its slab,
    /// no element longer than half the fastener spacing, joints without slab unknowns.
    #[test]
    fn default_mesh() {
        let p = TrackParams::default();
        let m = Mesh::new(&p, 2);
        assert_eq!(m.nodes(), 17 * p.slabs + 1);
        for (k, &i) in m.fastener_node.iter().enumerate() {
            let (s, f) = (k / p.fasteners_per_slab, k % p.fasteners_per_slab);
            assert!((m.x[i] - p.fastener_x(s, f)).abs() < 1e-12);
            assert_eq!(m.node_slab[i], Some(s));
        }
        for e in 0..m.nodes() - 1 {
            assert!(
                m.length(e) <= 0.5 * p.fastener_spacing + 1e-12,
                "element {e}"
            );
        }
        // The joint after the first slab.
        let (e, _) = m.locate(p.slab_length + 0.5 * p.slab_joint);
        assert_eq!(m.element_slab[e], None);
        assert!((m.length(e) - p.slab_joint).abs() < 1e-12);
        assert_eq!(m.node_slab[m.nodes() - 1], None);
        let (e, xi) = m.locate(p.length());
        assert_eq!((e, xi), (m.nodes() - 2, 1.0));
    }

    /// The same free–free slab by the finite elements of the track's mesh (16 Hermite elements per
    /// slab: between the fasteners and to the slab ends): its flexible frequencies within 0.06 Hz of
    /// 30.1, 83.0, 162.7 Hz too, and two rigid-body modes at zero (below 1e-3 Hz, round-off of the
    /// generalized eigenproblem).
    #[test]
    fn free_free_slab_frequencies_by_finite_elements() {
        let t = TrackParams::default();
        let mesh = Mesh::new(&t, 2);
        let nodes: Vec<f64> = mesh
            .x
            .iter()
            .zip(&mesh.node_slab)
            .filter(|(_, s)| **s == Some(0))
            .map(|(&x, _)| x)
            .collect();
        assert_eq!(nodes.len(), 17, "16 elements on the slab");
        let n = 2 * nodes.len();
        let (ei, m) = (t.slab_ei() * 2.0, t.slab_mass() * 2.0);
        let mut k = Mat::<f64>::zeros(n, n);
        let mut mm = Mat::<f64>::zeros(n, n);
        for e in 0..nodes.len() - 1 {
            let l = nodes[e + 1] - nodes[e];
            let (ke, me) = (hermite::stiffness(ei, l), hermite::mass(m, l));
            for a in 0..4 {
                for b in 0..4 {
                    k[(2 * e + a, 2 * e + b)] += ke[a][b];
                    mm[(2 * e + a, 2 * e + b)] += me[a][b];
                }
            }
        }
        // K x = ω² M x as L⁻¹ K L⁻ᵀ y = ω² y with M = L Lᵀ.
        let l = mm.llt(Side::Lower).unwrap().L().to_owned();
        let mut c = k.clone();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l.as_ref(),
            c.as_mut(),
            faer::Par::Seq,
        );
        let mut c = c.transpose().to_owned();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l.as_ref(),
            c.as_mut(),
            faer::Par::Seq,
        );
        let mut ev: Vec<f64> = c.self_adjoint_eigenvalues(Side::Lower).unwrap();
        ev.sort_by(f64::total_cmp);
        let hz = |w2: f64| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
        assert!(
            hz(ev[0]) < 1e-3 && hz(ev[1]) < 1e-3,
            "{} {}",
            hz(ev[0]),
            hz(ev[1])
        );
        for (j, want) in [30.1, 83.0, 162.7].into_iter().enumerate() {
            let f = hz(ev[j + 2]);
            assert!((f - want).abs() < 0.06, "mode {j}: {f:.3} Hz vs {want} Hz");
        }
    }
}
