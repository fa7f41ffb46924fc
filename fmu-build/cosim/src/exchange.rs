//! The exchange buffers the master steps a system with: each component (`Node`) with
//! preallocated value-reference and value buffers for its connected inputs, its connected
//! outputs and its recorded outputs, and each connection resolved to buffer slots (`Link`).
//! Laid out by `assembly`, ordered by `order`, run by `master`.

use slabtrack_fmi_import::FmuInstance;

/// One connection, resolved to buffer slots.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Link {
    pub(crate) src: usize,
    pub(crate) src_slot: usize,
    pub(crate) dst: usize,
    pub(crate) dst_slot: usize,
    pub(crate) factor: f64,
    pub(crate) offset: f64,
}

/// Directional-derivative workspace of one component: ∂(connected outputs)/∂(connected inputs).
#[derive(Debug, Clone)]
pub(crate) struct Sensitivity {
    pub(crate) seed: Vec<f64>,
    pub(crate) column: Vec<f64>,
    /// Column-major `n_out × n_in`.
    pub(crate) jac: Vec<f64>,
}

/// One component with its preallocated exchange buffers.
pub(crate) struct Node {
    pub(crate) inst: FmuInstance,
    pub(crate) in_vrs: Vec<u32>,
    pub(crate) in_vals: Vec<f64>,
    /// The link feeding each input slot.
    pub(crate) in_links: Vec<usize>,
    pub(crate) out_vrs: Vec<u32>,
    pub(crate) out_vals: Vec<f64>,
    pub(crate) rec_vrs: Vec<u32>,
    pub(crate) rec_vals: Vec<f64>,
    pub(crate) rec_cols: Vec<usize>,
    /// Non-Real numeric outputs: (variable index, column).
    pub(crate) rec_other: Vec<(usize, usize)>,
    /// Some connected output depends directly on some connected input (step mode).
    pub(crate) feedthrough: bool,
    /// Has an input fed by a component that comes later in the exchange order.
    pub(crate) back_edge: bool,
    pub(crate) sens: Option<Sensitivity>,
}

/// A connection resolved to (component, variable index) pairs, before the buffers are laid out.
pub(crate) struct Resolved {
    pub(crate) src: usize,
    pub(crate) src_var: usize,
    pub(crate) dst: usize,
    pub(crate) dst_var: usize,
    pub(crate) factor: f64,
    pub(crate) offset: f64,
}
