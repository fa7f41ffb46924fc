//! The internal forces of the modal track, from its modal fields.
//!
//! Each beam's bending moment is −EI w″ of its own modal series (sagging positive with w
//! downward, as the finite-element track's): the rail's and the base's EI Σ (kπ/L)² φ_k q_k,
//! each slab's from the second derivatives of its flexible modes (the rigid ones do not bend).
//! The fastener forces K_rs (w_r − w_s) + C_rs (ẇ_r − ẇ_s) at the fasteners and the CA mortar
//! pressure (k_sh (w_s − w_h) + c_sh (ẇ_s − ẇ_h)) / b_s under the slabs are the laws the
//! assembly integrates, read from the fields.
//!
//! A truncated modal series converges in the moment more slowly than in the displacement: a
//! point load's moment has a kink the series rounds off, its terms falling as 1/k² against
//! the displacement's 1/k⁴; `tests/structure.rs` measures the rail's moment under a wheel
//! against the finite-element track's as the rail's modes grow. The moments are read at every
//! fastener and midway between neighbouring fasteners, and under the wheels.

use super::ModalSystem;
use crate::fe::InternalForces;
use crate::state::Beam;

impl ModalSystem {
    /// The points the internal forces are read at — every fastener and the middle between
    /// neighbouring fasteners, in increasing x — and the fasteners' positions, m.
    pub fn force_points(&self) -> (Vec<f64>, Vec<f64>) {
        let p = &self.track.params;
        let fasteners: Vec<f64> = (0..p.slabs)
            .flat_map(|s| (0..p.fasteners_per_slab).map(move |f| p.fastener_x(s, f)))
            .collect();
        let mut x = Vec::with_capacity(2 * fasteners.len());
        for (i, &xf) in fasteners.iter().enumerate() {
            if i > 0 {
                x.push(0.5 * (fasteners[i - 1] + xf));
            }
            x.push(xf);
        }
        (x, fasteners)
    }

    /// The internal forces of the current state with the wheels at `x` (into `out`, sized by
    /// [`ModalSystem::force_points`]; nothing allocates).
    pub fn internal_forces(&self, x: &[f64], out: &mut InternalForces) {
        let p = &self.track.params;
        let lay = &self.lay;
        let (q, v) = (&self.state.q, &self.state.v);
        let rail_q = &q[lay.rail0()..lay.rail0() + lay.nr];
        let base_q = &q[lay.base0()..lay.base0() + lay.nh];
        for (i, &xi) in out.x.iter().enumerate() {
            out.rail[i] = self.track.rail.moment(xi, rail_q);
            out.base[i] = self.track.base.moment(xi, base_q);
            let (s, local) = self.track.slab_at(xi);
            let start = p.slab_start(s);
            if xi >= start && xi <= start + p.slab_length {
                let o = lay.slab(s);
                out.slab[i] = self.track.slab.moment(local, &q[o..o + lay.per_slab]);
                let dw = self.beam_value(xi, Beam::Slab, q) - self.beam_value(xi, Beam::Base, q);
                let dv = self.beam_value(xi, Beam::Slab, v) - self.beam_value(xi, Beam::Base, v);
                out.mortar[i] = (p.mortar_stiffness * dw + p.mortar_damping * dv) / p.slab_width;
            } else {
                out.slab[i] = f64::NAN;
                out.mortar[i] = f64::NAN;
            }
        }
        for (m, &xw) in out.rail_wheel.iter_mut().zip(x) {
            *m = self.track.rail.moment(xw, rail_q);
        }
        for (f, &xf) in out.fastener.iter_mut().zip(&out.fastener_x) {
            let dw = self.beam_value(xf, Beam::Rail, q) - self.beam_value(xf, Beam::Slab, q);
            let dv = self.beam_value(xf, Beam::Rail, v) - self.beam_value(xf, Beam::Slab, v);
            *f = p.fastener_stiffness * dw + p.fastener_damping * dv;
        }
    }
}
