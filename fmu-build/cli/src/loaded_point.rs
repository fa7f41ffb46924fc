//! Where `slabtrack receptance` loads the track, for the receptances it draws and the
//! calibration it fits: the loaded fastener and the bay beside it, with the transfer points
//! beyond.

use slabtrack::fe::FeSystem;
use slabtrack::params::{Scenario, Settlement};

/// The transfer receptances' distances from the loaded fastener, in fastener bays.
pub const TRANSFER_BAYS: [usize; 3] = [1, 4, 16];

/// The loaded fastener's index: nearest the zone's middle (the track's on a flat track), with
/// the next fastener on the same slab (so the bay's middle is a node, with an even number of
/// elements per bay) and the farthest transfer point on the track.
pub fn loaded_fastener(
    sys: &FeSystem,
    s: &Scenario,
    settlement: &Settlement,
    flat: bool,
) -> Result<usize, String> {
    let fx: Vec<f64> = sys.mesh.fastener_x();
    let far = TRANSFER_BAYS[TRANSFER_BAYS.len() - 1];
    let aim = if flat {
        0.5 * s.track.length()
    } else {
        let z = settlement.intervals();
        0.5 * (z[0].0 + z[0].1)
    };
    let per = s.track.fasteners_per_slab;
    (0..fx.len().saturating_sub(far))
        .filter(|k| (k + 1) % per != 0)
        .min_by(|&a, &b| (fx[a] - aim).abs().total_cmp(&(fx[b] - aim).abs()))
        .ok_or_else(|| format!("the track has fewer than {} fasteners", far + 2))
}

/// The loaded fastener's position and the middle of the bay beside it, m.
pub fn loaded_bay(
    sys: &FeSystem,
    s: &Scenario,
    settlement: &Settlement,
    flat: bool,
) -> Result<(f64, f64), String> {
    let k = loaded_fastener(sys, s, settlement, flat)?;
    let x = |k: usize| sys.mesh.x[sys.mesh.fastener_node[k]];
    Ok((x(k), 0.5 * (x(k) + x(k + 1))))
}
