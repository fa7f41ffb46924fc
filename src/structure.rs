//! The track structure at one instant: the peaks of its internal forces over the whole track,
//! the settlement zone's void, and their envelopes along the track over a passage.
//!
//! The internal forces are the finite-element track's ([`crate::fe::InternalForces`]: each
//! beam's moment from its elements' end forces, the fasteners' and the mortar's forces) or the
//! modal track's ([`crate::modal::ModalSystem::internal_forces`]: each beam's moment from its
//! modes' second derivatives, read at the fasteners and midway between them). Stresses are extreme-fibre bending stresses σ = |M| / W:
//! the rail's larger of |M| / W_head and |M| / W_foot (sagging, M > 0, compresses the head and
//! pulls the foot; hogging the reverse), the slab's and the base's |M| b h² / 6 (a rectangle:
//! tension at one face, the same compression at the other).
//!
//! The void: a zone point is unsupported where the base stands above the settled surface,
//! s(x_j) − u_h(x_j) > 0, and the pattern lets it hang (gapped, partial; the contact pattern's
//! support is bilateral: no void). `zone.void_length` is the longest run of unsupported
//! neighbouring points (the sum of the lengths they stand for; the points of two troughs are
//! not neighbours), `zone.void_gap` the largest gap among them.
//!
//! On two rails ([`crate::fe::TwoRailForces`]) each rail's moment and fastener forces, the
//! full section's slab and base moments (their stress |M| b h² / 6 with b the full width), the
//! mortar pressure at both edges of the slab and the gap under both edges of the base: each
//! peak is the largest over both rails or both edges, the void's length the longest run under
//! either edge.
//!
//! The static state ([`StructureFields::at_rest`]) is the settled track under gravity alone,
//! before the train arrives: the static equilibrium of the track without the vehicle and its
//! wheels, the zone under the pattern's contact rule, solved on a system of its own so that the
//! passage's own start is untouched.

use crate::SolveError;
use crate::fe::{InternalForces, TwoRailForces, TwoRailTrack};
use crate::outputs::STRUCTURE;
use crate::params::{Pattern, Scenario, TrackParams};
use crate::system::System;

/// Why the two-rail track at rest cannot be built (a validated scenario always can).
const POINTS_ACROSS: &str = "the two-rail track needs numerics.zone_points_across ≥ 2";

/// Number of [`STRUCTURE`] columns.
pub const COLUMNS: usize = STRUCTURE.len();

/// Where the structure's outputs are computed, sized once for a system.
#[derive(Clone, Debug)]
pub struct StructureFields {
    forces: Option<InternalForces>,
    two: Option<Box<TwoRailForces>>,
    w_head: f64,
    w_foot: f64,
    w_slab: f64,
    w_base: f64,
    hangs: bool,
    zone_u: Vec<f64>,
    zone_gap: Vec<f64>,
}

/// The largest of `values` with its position (the first where equal); (NaN, NaN) when empty
/// or all NaN.
fn peak(values: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    values.fold((f64::NAN, f64::NAN), |(m, at), (v, x)| {
        if v > m || m.is_nan() && !v.is_nan() {
            (v, x)
        } else {
            (m, at)
        }
    })
}

impl StructureFields {
    /// The fields of `system` assembled for `scenario`.
    pub fn new(system: &System, scenario: &Scenario) -> Self {
        let t: &TrackParams = &scenario.track;
        let nz = system.zone_x().len();
        let (forces, two) = match system {
            System::Fe(fe) => (Some(InternalForces::new(fe)), None),
            System::Modal(m) => {
                let (x, fastener_x) = m.force_points();
                (
                    Some(InternalForces::on_points(x, fastener_x, m.n_wheels())),
                    None,
                )
            }
            System::TwoRail(t) => (None, Some(Box::new(TwoRailForces::new(t.track())))),
        };
        // The full section of two rails is twice as wide.
        let sections = if two.is_some() { 2.0 } else { 1.0 };
        Self {
            forces,
            two,
            w_head: t.rail_section_modulus_head,
            w_foot: t.rail_section_modulus_foot,
            w_slab: sections * t.slab_section_modulus(),
            w_base: sections * t.base_section_modulus(),
            hangs: scenario.settlement.pattern != Pattern::Contact,
            zone_u: vec![0.0; nz],
            zone_gap: vec![0.0; nz],
        }
    }

    /// The fields of the two-rail track `track` of `scenario` (given wheel loads:
    /// [`StructureFields::update_given`]).
    pub fn two_rails(track: &TwoRailTrack, scenario: &Scenario) -> Self {
        let t: &TrackParams = &scenario.track;
        Self {
            forces: None,
            two: Some(Box::new(TwoRailForces::new(track))),
            w_head: t.rail_section_modulus_head,
            w_foot: t.rail_section_modulus_foot,
            w_slab: 2.0 * t.slab_section_modulus(),
            w_base: 2.0 * t.base_section_modulus(),
            hangs: scenario.settlement.pattern != Pattern::Contact,
            zone_u: Vec::new(),
            zone_gap: Vec::new(),
        }
    }

    /// The internal forces of the last [`StructureFields::update`] (the one-rail tracks).
    pub fn forces(&self) -> Option<&InternalForces> {
        self.forces.as_ref()
    }

    /// The two-rail track's internal forces of the last update (two rails only).
    pub fn two_rail_forces(&self) -> Option<&TwoRailForces> {
        self.two.as_deref()
    }

    /// The gap s − u_h at each zone point of the last update, m.
    pub fn zone_gap(&self) -> &[f64] {
        &self.zone_gap
    }

    /// The rail's extreme-fibre stress for the moment `m`, Pa.
    pub fn rail_stress(&self, m: f64) -> f64 {
        m.abs() / self.w_head.min(self.w_foot)
    }

    /// The slab's extreme-fibre stress for the moment `m`, Pa.
    pub fn slab_stress(&self, m: f64) -> f64 {
        m.abs() / self.w_slab
    }

    /// The base's extreme-fibre stress for the moment `m`, Pa.
    pub fn base_stress(&self, m: f64) -> f64 {
        m.abs() / self.w_base
    }

    /// Computes the structure's state with the wheels at `x` and writes the [`STRUCTURE`]
    /// columns into `out` (nothing allocates).
    pub fn update(&mut self, system: &System, x: &[f64], out: &mut [f64; COLUMNS]) {
        out.fill(f64::NAN);
        match (self.forces.as_mut(), system) {
            (Some(f), System::Fe(fe)) => fe.internal_forces(x, f),
            (Some(f), System::Modal(m)) => m.internal_forces(x, f),
            (_, System::TwoRail(t)) => {
                if let Some(two) = self.two.as_deref_mut() {
                    t.track()
                        .internal_forces(x, &system.state().wheel_force, two);
                    self.two_rail_columns(x, out);
                }
                return;
            }
            (None, _) => {}
        }
        if let Some(f) = &self.forces {
            let rail = peak(
                f.rail
                    .iter()
                    .zip(&f.x)
                    .chain(f.rail_wheel.iter().zip(x))
                    .map(|(&m, &xi)| (self.rail_stress(m), xi)),
            );
            let fastener = peak(
                f.fastener
                    .iter()
                    .zip(&f.fastener_x)
                    .map(|(&v, &xi)| (v, xi)),
            );
            let tension = peak(
                f.fastener
                    .iter()
                    .zip(&f.fastener_x)
                    .map(|(&v, &xi)| (-v, xi)),
            );
            let slab = peak(
                f.slab
                    .iter()
                    .zip(&f.x)
                    .map(|(&m, &xi)| (self.slab_stress(m), xi)),
            );
            let base = peak(
                f.base
                    .iter()
                    .zip(&f.x)
                    .map(|(&m, &xi)| (self.base_stress(m), xi)),
            );
            let mortar = peak(f.mortar.iter().zip(&f.x).map(|(&v, &xi)| (v, xi)));
            let pull = peak(f.mortar.iter().zip(&f.x).map(|(&v, &xi)| (-v, xi)));
            write_peaks(out, [rail, fastener, tension, slab, base, mortar, pull]);
        }
        system.zone_displacements(&mut self.zone_u);
        let (surface, weight) = (system.zone_surface(), system.zone_weight());
        for j in 0..self.zone_u.len() {
            self.zone_gap[j] = surface[j] - self.zone_u[j];
        }
        let (longest, gap) = void(system.zone_x(), weight, &self.zone_gap, self.hangs);
        out[COLUMNS - 2] = longest;
        out[COLUMNS - 1] = gap;
    }
}

impl StructureFields {
    /// Computes the structure of the two-rail `track` under the wheel loads of its last solve
    /// under given loads, the wheels at `x`, and writes the [`STRUCTURE`] columns into `out`
    /// (fields of [`StructureFields::two_rails`]; nothing allocates).
    pub fn update_given(&mut self, track: &TwoRailTrack, x: &[f64], out: &mut [f64; COLUMNS]) {
        out.fill(f64::NAN);
        if let Some(two) = self.two.as_deref_mut() {
            track.internal_forces_given(x, two);
            self.two_rail_columns(x, out);
        }
    }

    /// The [`STRUCTURE`] columns of the two-rail forces just recovered: each peak over both
    /// rails or both edges.
    fn two_rail_columns(&self, x: &[f64], out: &mut [f64; COLUMNS]) {
        let Some(f) = self.two.as_deref() else { return };
        let nodes = f.x();
        let fx = f.fastener_x();
        let rail = peak(
            both(&f.rail, nodes)
                .chain(f.rail_wheel.iter().zip(x))
                .map(|(&m, &xi)| (self.rail_stress(m), xi)),
        );
        let fastener = peak(both(&f.fastener, fx).map(|(&v, &xi)| (v, xi)));
        let tension = peak(both(&f.fastener, fx).map(|(&v, &xi)| (-v, xi)));
        let slab = peak(
            f.slab
                .iter()
                .zip(nodes)
                .map(|(&m, &xi)| (self.slab_stress(m), xi)),
        );
        let base = peak(
            f.base
                .iter()
                .zip(nodes)
                .map(|(&m, &xi)| (self.base_stress(m), xi)),
        );
        let mortar = peak(both(&f.mortar, nodes).map(|(&v, &xi)| (v, xi)));
        let pull = peak(both(&f.mortar, nodes).map(|(&v, &xi)| (-v, xi)));
        write_peaks(out, [rail, fastener, tension, slab, base, mortar, pull]);
        let (mut longest, mut gap) = (0.0f64, 0.0f64);
        for g in &f.zone_gap {
            let (l, h) = void(&f.zone_x, &f.zone_weight, g, self.hangs);
            longest = longest.max(l);
            gap = gap.max(h);
        }
        out[COLUMNS - 2] = longest;
        out[COLUMNS - 1] = gap;
    }
}

/// Both rails' (or edges') values, each with its position.
fn both<'a>(v: &'a [Vec<f64>; 2], at: &'a [f64]) -> impl Iterator<Item = (&'a f64, &'a f64)> {
    v[0].iter().zip(at).chain(v[1].iter().zip(at))
}

/// The longest run of neighbouring zone points (at `zx`, each standing for `weight`) where
/// the gap `gap` is positive and the pattern lets the base hang, and the largest gap there.
fn void(zx: &[f64], weight: &[f64], gap: &[f64], hangs: bool) -> (f64, f64) {
    let (mut run, mut longest, mut largest) = (0.0f64, 0.0f64, 0.0f64);
    for j in 0..gap.len() {
        let g = gap[j];
        // Two troughs' points are not neighbours: a run ends between them.
        if j > 0 && zx[j] - zx[j - 1] > 0.5 * (weight[j] + weight[j - 1]) * (1.0 + 1e-9) {
            run = 0.0;
        }
        if hangs && g > 0.0 {
            run += weight[j];
            longest = longest.max(run);
            largest = largest.max(g);
        } else {
            run = 0.0;
        }
    }
    (longest, largest)
}

/// The settled track at rest under gravity alone ([`StructureFields::at_rest`]).
#[derive(Clone, Debug)]
pub struct AtRest {
    /// Its fields (for [`Envelope::push_static`]).
    pub fields: StructureFields,
    /// Its [`STRUCTURE`] columns.
    pub row: [f64; COLUMNS],
    /// Whether every point of the zone bears on the settled surface, by the solve's own
    /// contact set (always under the contact pattern, never under the gapped one).
    pub zone_bears: bool,
}

impl StructureFields {
    /// The structure of the settled track of `scenario` at rest under gravity alone, before
    /// the train arrives: the static equilibrium of the track built on its own, without the
    /// vehicle and without wheels, the zone under the pattern's contact rule. Builds a system:
    /// once, before a run.
    pub fn at_rest(scenario: &Scenario) -> Result<AtRest, SolveError> {
        let mut system = if scenario.track.rails == 2 {
            System::two_rail_pressed(scenario, 0)
                .map_err(|_| SolveError::Unsupported(POINTS_ACROSS))?
        } else {
            System::new(scenario, false, 0)
        };
        system.equilibrate_loads(&[], &[])?;
        let mut fields = Self::new(&system, scenario);
        let mut row = [f64::NAN; COLUMNS];
        fields.update(&system, &[], &mut row);
        let zone_bears = system.state().zone_active.iter().all(|&a| a);
        Ok(AtRest {
            fields,
            row,
            zone_bears,
        })
    }
}

/// Writes the peaks (value, where) of the rail, the fasteners' compression and tension, the slab,
/// the base and the mortar's pressure and tension into the first [`STRUCTURE`] columns; a
/// tension that never arose is 0.
fn write_peaks(out: &mut [f64; COLUMNS], peaks: [(f64, f64); 7]) {
    let [rail, fastener, tension, slab, base, mortar, pull] = peaks;
    let values = [
        rail,
        fastener,
        (tension.0.max(0.0), tension.1),
        slab,
        base,
        mortar,
        (pull.0.max(0.0), pull.1),
    ];
    for (k, (v, at)) in values.into_iter().enumerate() {
        out[2 * k] = v;
        out[2 * k + 1] = at;
    }
}

/// The least and the largest value of a quantity at each of its points over the updates taken,
/// and its value in the static state.
#[derive(Clone, Debug)]
pub struct Band {
    /// Least value at each point.
    pub min: Vec<f64>,
    /// Largest value at each point.
    pub max: Vec<f64>,
    /// The value in the static state under gravity alone ([`Envelope::push_static`]; NaN
    /// until then).
    pub at_rest: Vec<f64>,
}

impl Band {
    fn new(n: usize) -> Self {
        Band {
            min: vec![f64::NAN; n],
            max: vec![f64::NAN; n],
            at_rest: vec![f64::NAN; n],
        }
    }

    /// Takes as the static state at each point the one of `a` and `b` (the two rails or
    /// edges) that `pick` chooses.
    fn set_static_of(&mut self, a: &[f64], b: &[f64], pick: fn(f64, f64) -> f64) {
        for ((s, &u), &v) in self.at_rest.iter_mut().zip(a).zip(b) {
            *s = pick(u, v);
        }
    }

    fn push(&mut self, v: &[f64]) {
        for (i, &x) in v.iter().enumerate() {
            if x.is_finite() {
                if self.min[i].is_nan() || x < self.min[i] {
                    self.min[i] = x;
                }
                if self.max[i].is_nan() || x > self.max[i] {
                    self.max[i] = x;
                }
            }
        }
    }
}

/// The envelopes along the track over a passage (finite elements): each beam's moment and the
/// mortar pressure at the nodes, the fastener forces at the fasteners, the gap s − u_h at the
/// zone points; and their values in the static state under gravity alone.
///
/// On two rails each band is over both rails (the rail's moment, the fastener forces) or both
/// edges (the mortar pressure, the gap), the slab's and the base's moments the full section's,
/// and the static state at each point the rail's or the edge's of larger magnitude (the gap:
/// the larger).
#[derive(Clone, Debug)]
pub struct Envelope {
    /// Node positions, m.
    pub x: Vec<f64>,
    /// Rail moment, N·m.
    pub rail: Band,
    /// Slab moment, N·m.
    pub slab: Band,
    /// Base moment, N·m.
    pub base: Band,
    /// CA mortar pressure, Pa.
    pub mortar: Band,
    /// Fastener positions, m.
    pub fastener_x: Vec<f64>,
    /// Fastener forces, N.
    pub fastener: Band,
    /// Zone points' positions, m.
    pub zone_x: Vec<f64>,
    /// Settled surface at the zone points, m.
    pub zone_surface: Vec<f64>,
    /// Gap s − u_h at the zone points, m (negative: the base bears on, or below, the surface).
    pub gap: Band,
    updates: usize,
    /// The sections' width in half-track widths: 1 on one rail, 2 on two (the slab's and
    /// the base's section moduli scale with it).
    sections: f64,
}

impl Envelope {
    /// The envelopes of `fields` on `system` (`None` without internal forces).
    pub fn new(fields: &StructureFields, system: &System) -> Option<Self> {
        if let Some(f) = fields.two_rail_forces() {
            let n = f.x().len();
            let nz = f.zone_x.len();
            return Some(Envelope {
                x: f.x().to_vec(),
                rail: Band::new(n),
                slab: Band::new(n),
                base: Band::new(n),
                mortar: Band::new(n),
                fastener_x: f.fastener_x().to_vec(),
                fastener: Band::new(f.fastener_x().len()),
                zone_x: f.zone_x.clone(),
                zone_surface: f.zone_surface.clone(),
                gap: Band::new(nz),
                updates: 0,
                sections: 2.0,
            });
        }
        let f = fields.forces()?;
        let n = f.x.len();
        let nz = system.zone_x().len();
        Some(Envelope {
            x: f.x.clone(),
            rail: Band::new(n),
            slab: Band::new(n),
            base: Band::new(n),
            mortar: Band::new(n),
            fastener_x: f.fastener_x.clone(),
            fastener: Band::new(f.fastener.len()),
            zone_x: system.zone_x().to_vec(),
            zone_surface: system.zone_surface().to_vec(),
            gap: Band::new(nz),
            updates: 0,
            sections: 1.0,
        })
    }

    /// Takes the state of the last [`StructureFields::update`] (nothing allocates).
    pub fn push(&mut self, fields: &StructureFields) {
        if let Some(f) = fields.two_rail_forces() {
            for r in 0..2 {
                self.rail.push(&f.rail[r]);
                self.mortar.push(&f.mortar[r]);
                self.fastener.push(&f.fastener[r]);
                self.gap.push(&f.zone_gap[r]);
            }
            self.slab.push(&f.slab);
            self.base.push(&f.base);
            self.updates += 1;
            return;
        }
        let Some(f) = fields.forces() else { return };
        self.rail.push(&f.rail);
        self.slab.push(&f.slab);
        self.base.push(&f.base);
        self.mortar.push(&f.mortar);
        self.fastener.push(&f.fastener);
        self.gap.push(fields.zone_gap());
        self.updates += 1;
    }

    /// Takes the state of `fields` ([`StructureFields::at_rest`]) as the static state (it does
    /// not count in the least and the largest values).
    pub fn push_static(&mut self, fields: &StructureFields) {
        if let Some(f) = fields.two_rail_forces() {
            let larger = |u: f64, v: f64| if v.abs() > u.abs() { v } else { u };
            self.rail.set_static_of(&f.rail[0], &f.rail[1], larger);
            self.mortar
                .set_static_of(&f.mortar[0], &f.mortar[1], larger);
            self.fastener
                .set_static_of(&f.fastener[0], &f.fastener[1], larger);
            self.gap
                .set_static_of(&f.zone_gap[0], &f.zone_gap[1], f64::max);
            self.slab.at_rest.copy_from_slice(&f.slab);
            self.base.at_rest.copy_from_slice(&f.base);
            return;
        }
        let Some(f) = fields.forces() else { return };
        self.rail.at_rest.copy_from_slice(&f.rail);
        self.slab.at_rest.copy_from_slice(&f.slab);
        self.base.at_rest.copy_from_slice(&f.base);
        self.mortar.at_rest.copy_from_slice(&f.mortar);
        self.fastener.at_rest.copy_from_slice(&f.fastener);
        self.gap.at_rest.copy_from_slice(fields.zone_gap());
    }

    /// Updates taken.
    pub fn updates(&self) -> usize {
        self.updates
    }

    fn bands(&self) -> [&Band; 6] {
        [
            &self.rail,
            &self.slab,
            &self.base,
            &self.mortar,
            &self.fastener,
            &self.gap,
        ]
    }

    fn bands_mut(&mut self) -> [&mut Band; 6] {
        [
            &mut self.rail,
            &mut self.slab,
            &mut self.base,
            &mut self.mortar,
            &mut self.fastener,
            &mut self.gap,
        ]
    }

    /// The least and the largest values taken so far, to be restored with
    /// [`Envelope::restore`] (allocates: a state's copy).
    pub fn extremes(&self) -> EnvelopeExtremes {
        let mut e = EnvelopeExtremes {
            updates: self.updates,
            ..EnvelopeExtremes::default()
        };
        for b in self.bands() {
            e.min.extend_from_slice(&b.min);
            e.max.extend_from_slice(&b.max);
        }
        e
    }

    /// Number of values of each of [`EnvelopeExtremes`]'s vectors.
    pub fn values(&self) -> usize {
        self.bands().iter().map(|b| b.min.len()).sum()
    }

    /// Whether `extremes` are of envelopes of this shape.
    pub fn fits(&self, extremes: &EnvelopeExtremes) -> bool {
        extremes.min.len() == self.values() && extremes.max.len() == self.values()
    }

    /// Restores the least and the largest values of [`Envelope::extremes`] (`None`: as before
    /// any update); the static state is kept. Returns false, changing nothing, when `extremes`
    /// are of envelopes of another shape ([`Envelope::fits`]).
    pub fn restore(&mut self, extremes: Option<&EnvelopeExtremes>) -> bool {
        let Some(e) = extremes else {
            for b in self.bands_mut() {
                b.min.fill(f64::NAN);
                b.max.fill(f64::NAN);
            }
            self.updates = 0;
            return true;
        };
        if !self.fits(e) {
            return false;
        }
        let mut at = 0;
        for b in self.bands_mut() {
            let len = b.min.len();
            b.min.copy_from_slice(&e.min[at..at + len]);
            b.max.copy_from_slice(&e.max[at..at + len]);
            at += len;
        }
        self.updates = e.updates;
        true
    }
}

/// The least and the largest values of an [`Envelope`]'s quantities, one after the other, as a
/// state to save and restore (a quantity not yet taken is NaN, serialized as `null`).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct EnvelopeExtremes {
    /// Least values.
    #[serde(with = "nan_as_null")]
    pub min: Vec<f64>,
    /// Largest values.
    #[serde(with = "nan_as_null")]
    pub max: Vec<f64>,
    /// Updates taken.
    pub updates: usize,
}

/// Equal when every value is the same bit for bit (NaN included).
impl PartialEq for EnvelopeExtremes {
    fn eq(&self, other: &Self) -> bool {
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        self.updates == other.updates && same(&self.min, &other.min) && same(&self.max, &other.max)
    }
}

/// A vector of numbers in which NaN is written as `null` (JSON has no NaN) and read back.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let v: Vec<Option<f64>> = v.iter().map(|&x| (!x.is_nan()).then_some(x)).collect();
        v.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v = Vec::<Option<f64>>::deserialize(d)?;
        Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

/// The columns of `envelope.csv`: each quantity's least and largest value over the passage and
/// its static value (at rest under gravity alone, before the train arrives), and the
/// extreme-fibre stresses of the moments' envelope.
pub const ENVELOPE_COLUMNS: &str = "x_m,rail_moment_min_Nm,rail_moment_max_Nm,rail_moment_static_Nm,rail_stress_max_Pa,\
slab_moment_min_Nm,slab_moment_max_Nm,slab_moment_static_Nm,slab_stress_max_Pa,\
base_moment_min_Nm,base_moment_max_Nm,base_moment_static_Nm,base_stress_max_Pa,\
mortar_pressure_min_Pa,mortar_pressure_max_Pa,mortar_pressure_static_Pa,\
fastener_force_min_N,fastener_force_max_N,fastener_force_static_N,\
gap_min_m,gap_max_m,gap_static_m,settled_surface_m";

/// Number of columns of `envelope.csv`.
const CSV_COLUMNS: usize = 23;

impl Envelope {
    /// Writes `envelope.csv`: a row at every node (moments, mortar pressure, the fastener's
    /// force where a fastener is) and at every zone point (the gap and the settled surface), in
    /// increasing x; a quantity a row does not carry is empty. `track` gives the section moduli
    /// of the stress columns. Values are written as they round-trip ([`Envelope::read_csv`]).
    pub fn write_csv(&self, path: &std::path::Path, track: &TrackParams) -> std::io::Result<()> {
        use std::io::Write;
        let cell = |v: f64| {
            if v.is_finite() {
                format!("{v}")
            } else {
                String::new()
            }
        };
        let stress = |b: &Band, i: usize, w: f64| b.min[i].abs().max(b.max[i].abs()) / w;
        let w_rail = track
            .rail_section_modulus_head
            .min(track.rail_section_modulus_foot);
        let mut rows: Vec<(f64, String)> = Vec::with_capacity(self.x.len() + self.zone_x.len());
        for (i, &x) in self.x.iter().enumerate() {
            let f = self.fastener_x.iter().position(|&xf| (xf - x).abs() < 1e-9);
            let fastener = f.map_or(",,".to_string(), |k| {
                format!(
                    "{},{},{}",
                    cell(self.fastener.min[k]),
                    cell(self.fastener.max[k]),
                    cell(self.fastener.at_rest[k])
                )
            });
            let mut line = format!("{x}");
            for (b, w) in [
                (&self.rail, w_rail),
                (&self.slab, self.sections * track.slab_section_modulus()),
                (&self.base, self.sections * track.base_section_modulus()),
            ] {
                line += &format!(
                    ",{},{},{},{}",
                    cell(b.min[i]),
                    cell(b.max[i]),
                    cell(b.at_rest[i]),
                    cell(stress(b, i, w))
                );
            }
            line += &format!(
                ",{},{},{},{fastener},,,,",
                cell(self.mortar.min[i]),
                cell(self.mortar.max[i]),
                cell(self.mortar.at_rest[i])
            );
            rows.push((x, line));
        }
        for (j, &x) in self.zone_x.iter().enumerate() {
            let line = format!(
                "{x}{},{},{},{},{}",
                ",".repeat(18),
                cell(self.gap.min[j]),
                cell(self.gap.max[j]),
                cell(self.gap.at_rest[j]),
                cell(self.zone_surface[j])
            );
            rows.push((x, line));
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "{ENVELOPE_COLUMNS}")?;
        for (_, line) in rows {
            writeln!(out, "{line}")?;
        }
        out.flush()
    }

    /// Reads an `envelope.csv` of [`Envelope::write_csv`] back (the updates taken are not
    /// stored: 0). A node row is one with a rail moment column, a zone row one with a settled
    /// surface; an empty cell is NaN.
    pub fn read_csv(path: &std::path::Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
        let mut lines = text.lines();
        if lines.next() != Some(ENVELOPE_COLUMNS) {
            return Err("not an envelope.csv: its header differs".into());
        }
        let mut e = Envelope {
            x: Vec::new(),
            rail: Band::new(0),
            slab: Band::new(0),
            base: Band::new(0),
            mortar: Band::new(0),
            fastener_x: Vec::new(),
            fastener: Band::new(0),
            zone_x: Vec::new(),
            zone_surface: Vec::new(),
            gap: Band::new(0),
            updates: 0,
            sections: 1.0,
        };
        let push = |b: &mut Band, c: &[f64]| {
            b.min.push(c[0]);
            b.max.push(c[1]);
            b.at_rest.push(c[2]);
        };
        for (n, line) in lines.enumerate() {
            let mut c = [f64::NAN; CSV_COLUMNS];
            let mut cells = 0;
            for (j, cell) in line.split(',').enumerate() {
                if j >= CSV_COLUMNS {
                    return Err(format!("line {}: more than {CSV_COLUMNS} cells", n + 2));
                }
                cells += 1;
                if !cell.is_empty() {
                    c[j] = cell
                        .parse()
                        .map_err(|_| format!("line {}: {cell:?} is not a number", n + 2))?;
                }
            }
            if cells != CSV_COLUMNS {
                return Err(format!(
                    "line {}: {cells} cells, expected {CSV_COLUMNS}",
                    n + 2
                ));
            }
            if c[22].is_finite() {
                e.zone_x.push(c[0]);
                e.zone_surface.push(c[22]);
                push(&mut e.gap, &c[19..22]);
            } else {
                e.x.push(c[0]);
                push(&mut e.rail, &c[1..4]);
                push(&mut e.slab, &c[5..8]);
                push(&mut e.base, &c[9..12]);
                push(&mut e.mortar, &c[13..16]);
                if c[16..19].iter().any(|v| v.is_finite()) {
                    e.fastener_x.push(c[0]);
                    push(&mut e.fastener, &c[16..19]);
                }
            }
        }
        Ok(e)
    }
}
