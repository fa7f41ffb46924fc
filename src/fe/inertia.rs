//! The mass and damping terms of the Newmark right-hand side, element by element.
//!
//! r = g + M w_m + C w_c needs the track's mass and damping matrices times two vectors every
//! step. Assembled into 6 × 6 node blocks they are mostly zeros — the mass couples a beam only
//! with itself, the damping only rail with slab (fasteners) and slab with base (mortar) besides
//! the base's own subgrade — so the product is taken from the element matrices instead: per
//! element the three 4 × 4 consistent masses, the mortar's and the subgrade's 4 × 4 damping
//! matrices, and the fasteners' dampers at their nodes. Every 4 × 4 product is four vector
//! FMAs. [`MassDamping::apply`] equals the block product to round-off (tested).

use super::chain::{B, Slot, Vec6, nodes, nodes_mut};
use super::hermite::ElementMatrix;

/// The element matrices of the mass and damping terms.
///
/// Elements of one length and kind have the same matrices (the default mesh has three lengths,
/// and only the elements the zone's ends cut through differ in their subgrade part), so each
/// element holds an index into a short table of distinct matrix sets: the step reads the
/// table from cache instead of a copy per element from memory.
#[derive(Clone, Debug)]
pub struct MassDamping {
    /// Distinct matrix sets: masses of rail, slab (zero without slab) and base; mortar damping
    /// (slab against base, zero without slab); subgrade damping of the base.
    table: Vec<[ElementMatrix; 5]>,
    /// Each element's entry in `table`.
    kind: Vec<u32>,
    /// Fastener nodes.
    fasteners: Vec<u32>,
    /// Fastener damping, N·s/m.
    c_rs: f64,
    /// Slots without an unknown (simply supported ends, nodes without slab): node, slot.
    pub(crate) unused: Vec<(u32, u8)>,
}

/// Which matrix of an element.
pub(crate) const RAIL: usize = 0;
pub(crate) const SLAB: usize = 1;
pub(crate) const BASE: usize = 2;
pub(crate) const MORTAR: usize = 3;
pub(crate) const SUBGRADE: usize = 4;

impl MassDamping {
    /// An operator over `elements` elements (their matrix sets, in order).
    pub fn new(
        elements: Vec<[ElementMatrix; 5]>,
        fasteners: Vec<u32>,
        c_rs: f64,
        unused: Vec<(u32, u8)>,
    ) -> Self {
        let mut table: Vec<[ElementMatrix; 5]> = Vec::new();
        let kind = elements
            .iter()
            .map(|e| match table.iter().position(|t| t == e) {
                Some(i) => i as u32,
                None => {
                    table.push(*e);
                    (table.len() - 1) as u32
                }
            })
            .collect();
        Self {
            table,
            kind,
            fasteners,
            c_rs,
            unused,
        }
    }

    /// y = g + M x + C w (node-major vectors).
    pub fn apply(&self, g: &[f64], x: &[f64], w: &[f64], y: &mut [f64]) {
        struct Op<'a>(
            &'a MassDamping,
            &'a [f64],
            &'a [f64],
            &'a [f64],
            &'a mut [f64],
        );
        impl pulp::WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) {
                self.0.apply_impl(self.1, self.2, self.3, self.4)
            }
        }
        pulp::Arch::new().dispatch(Op(self, g, x, w, y));
    }

    #[inline(always)]
    fn apply_impl(&self, g: &[f64], x: &[f64], w: &[f64], y: &mut [f64]) {
        let (g, x, w, y) = (nodes(g), nodes(x), nodes(w), nodes_mut(y));
        let n = y.len();
        assert!(g.len() == n && x.len() == n && w.len() == n && self.kind.len() + 1 == n);
        y.copy_from_slice(g);
        let (r, s, h) = (
            Slot::RailW as usize,
            Slot::SlabW as usize,
            Slot::BaseW as usize,
        );
        for (e, &k) in self.kind.iter().enumerate() {
            let m = &self.table[k as usize];
            let (xa, xb) = (&x[e], &x[e + 1]);
            let (wa, wb) = (&w[e], &w[e + 1]);
            let pick = |a: &Vec6, b: &Vec6, k: usize| [a[k], a[k + 1], b[k], b[k + 1]];
            let mut out = [[0.0; 4]; 3];
            out[0] = mv4(&m[RAIL], &pick(xa, xb, r));
            out[1] = mv4(&m[SLAB], &pick(xa, xb, s));
            let mut base = mv4(&m[BASE], &pick(xa, xb, h));
            let (ws, wh) = (pick(wa, wb, s), pick(wa, wb, h));
            let d = [ws[0] - wh[0], ws[1] - wh[1], ws[2] - wh[2], ws[3] - wh[3]];
            let mortar = mv4(&m[MORTAR], &d);
            let sub = mv4(&m[SUBGRADE], &wh);
            for k in 0..4 {
                out[1][k] += mortar[k];
                base[k] += sub[k] - mortar[k];
            }
            out[2] = base;
            for (o, slot) in out.iter().zip([r, s, h]) {
                y[e][slot] += o[0];
                y[e][slot + 1] += o[1];
                y[e + 1][slot] += o[2];
                y[e + 1][slot + 1] += o[3];
            }
        }
        for &i in &self.fasteners {
            let i = i as usize;
            let f = self.c_rs * (w[i][r] - w[i][s]);
            y[i][r] += f;
            y[i][s] -= f;
        }
        for &(i, k) in &self.unused {
            y[i as usize][k as usize] = 0.0;
        }
        debug_assert_eq!(B, 6);
    }
}

/// y = m x for a symmetric 4 × 4 element matrix (so its rows are its columns).
#[inline(always)]
fn mv4(m: &ElementMatrix, x: &[f64; 4]) -> [f64; 4] {
    let mut y = [0.0; 4];
    for c in 0..4 {
        for r in 0..4 {
            y[r] += m[c][r] * x[c];
        }
    }
    y
}
