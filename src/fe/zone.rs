//! The subgrade's contact points inside the settlement zone, on the mesh.
//!
//! The points sample the zone's subgrade a spacing apart by the midpoint rule, as in the modal
//! discretization, so that both discretizations switch the same supports; each acts on the
//! base's deflection at its position through the Hermite shapes of the element it lies in.

use super::chain::{Slot, node, node_mut};
use super::hermite;
use super::mesh::Mesh;
use crate::contact::zone_points;
use crate::params::Settlement;

/// The subgrade's contact points inside the settlement zone.
#[derive(Clone, Debug)]
pub struct ZonePoints {
    /// Positions, m.
    pub x: Vec<f64>,
    /// Length each point stands for, m.
    pub weight: Vec<f64>,
    /// Settled surface s(x_j), m.
    pub surface: Vec<f64>,
    pub(super) elem: Vec<usize>,
    pub(super) shape: Vec<[f64; 4]>,
}

impl ZonePoints {
    /// The points of `settlement` about a `spacing` apart over each interval of its zone
    /// (midpoint rule: an interval of length L gets round(L / spacing) points of weight L / n),
    /// in increasing x, on `mesh`.
    pub(super) fn new(settlement: &Settlement, spacing: f64, mesh: &Mesh) -> Self {
        let (x, weight) = zone_points(settlement, spacing);
        let surface = x.iter().map(|&x| settlement.surface(x)).collect();
        let (elem, shape) = x
            .iter()
            .map(|&xj| {
                let (e, xi) = mesh.locate(xj);
                (e, hermite::shapes(mesh.length(e), xi))
            })
            .unzip();
        Self {
            x,
            weight,
            surface,
            elem,
            shape,
        }
    }

    /// b_jᵀ v: the base deflection (or velocity, …) of node-major `v` at point `j`.
    pub(super) fn value(&self, j: usize, v: &[f64]) -> f64 {
        let (e, n) = (self.elem[j], &self.shape[j]);
        let s = Slot::BaseW as usize;
        let (a, b) = (node(v, e), node(v, e + 1));
        n[0] * a[s] + n[1] * a[s + 1] + n[2] * b[s] + n[3] * b[s + 1]
    }

    /// v += f b_j.
    pub(super) fn add(&self, j: usize, f: f64, v: &mut [f64]) {
        let (e, n) = (self.elem[j], &self.shape[j]);
        let s = Slot::BaseW as usize;
        let a = node_mut(v, e);
        a[s] += f * n[0];
        a[s + 1] += f * n[1];
        let b = node_mut(v, e + 1);
        b[s] += f * n[2];
        b[s + 1] += f * n[3];
    }
}
