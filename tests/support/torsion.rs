//! The two-rail track as a torsion beam on an elastic roll foundation: the configuration in
//! which the closed form holds, shared by `tests/two_rails.rs` (the displacements) and
//! `tests/structure_two_rails.rs` (the recovered torque).

use slabtrack::Pattern;
use slabtrack::params::{Scenario, TrackParams};

/// The slab thin and soft (its G J about 1e-4 of the base's), tied to the base by a mortar 350
/// times stiffer than the subgrade, the fasteners stiff and the rails soft in bending, so that
/// the base alone carries a torque and the subgrade alone resists it; 10 m slabs, 15 fasteners
/// per slab, eight elements per fastener bay, level contact support.
pub fn torsion_beam() -> Scenario {
    let mut s = Scenario::default();
    let t = &mut s.track;
    t.rails = 2;
    t.slab_length = 10.0;
    t.slabs = 12;
    t.fasteners_per_slab = 15;
    t.slab_thickness = 0.05;
    t.slab_e = 1e9;
    t.mortar_stiffness = 1e11;
    t.fastener_stiffness = 1e10;
    t.rail_ei = 1e5;
    s.settlement.pattern = Pattern::Contact;
    s.settlement.depth = 0.0;
    s.numerics.elements_per_bay = 8;
    s
}

/// The subgrade's roll stiffness under the full width b, k_θ = k' b³ / 12 with k' = 2 k_g / b
/// per square metre, N·m per radian and metre.
pub fn roll_stiffness(t: &TrackParams) -> f64 {
    let b = 2.0 * t.base_width;
    2.0 * t.subgrade_stiffness / b * b.powi(3) / 12.0
}
