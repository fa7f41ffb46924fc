//! The conditions a scenario must meet: every parameter in its range, the conditions that tie
//! parameters together, and a passage that keeps the whole train on the track and has a bounded
//! number of steps.

use super::registry::SPECS;
use super::{Discretization, MAX_STEPS, ParamError, Scenario};

impl Scenario {
    /// Checks every parameter against its range and the conditions that tie them together.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (i, spec) in SPECS.iter().enumerate() {
            let value = self.get(i);
            if !value.is_finite() || value < spec.min || value > spec.max {
                return Err(spec.error(value, String::new()));
            }
        }
        let t = &self.track;
        let spec = |name: &str| &SPECS[Scenario::index_of(name).expect("known parameter")];
        let span = (t.fasteners_per_slab - 1) as f64 * t.fastener_spacing;
        if span >= t.slab_length {
            return Err(spec("fastener.spacing").error(
                t.fastener_spacing,
                format!(
                    " and {} fasteners must fit on a {} m slab",
                    t.fasteners_per_slab, t.slab_length
                ),
            ));
        }
        let s = &self.settlement;
        match &s.measured {
            None => {
                // Each trough inside the track, in its ranges, and none overlapping another.
                let mut troughs: Vec<(usize, super::Trough)> = std::iter::once(s.first())
                    .chain(s.troughs.iter().copied())
                    .enumerate()
                    .collect();
                for &(i, tr) in &troughs {
                    let which = if i == 0 {
                        String::new()
                    } else {
                        format!(" (settlement.trough {i})")
                    };
                    for (name, value) in [
                        ("settlement.wavelength", tr.wavelength),
                        ("settlement.depth", tr.depth),
                        ("settlement.start", tr.start),
                    ] {
                        let sp = spec(name);
                        if !value.is_finite() || value < sp.min || value > sp.max {
                            return Err(sp.error(value, which.clone()));
                        }
                    }
                    let end = tr.start + tr.wavelength;
                    if end > t.length() {
                        return Err(spec("settlement.start").error(
                            tr.start,
                            format!(
                                "{which} with the trough ending inside the {:.3} m track of {} \
                                 slabs (it ends at {end:.3} m): {}",
                                t.length(),
                                t.slabs,
                                self.track_fix(end, "settlement.start or settlement.wavelength"),
                            ),
                        ));
                    }
                }
                troughs.sort_by(|a, b| a.1.start.total_cmp(&b.1.start));
                for w in troughs.windows(2) {
                    let (before, after) = (w[0].1, w[1].1);
                    if after.start < before.start + before.wavelength {
                        let which = if w[1].0 == 0 {
                            String::new()
                        } else {
                            format!(" (settlement.trough {})", w[1].0)
                        };
                        return Err(spec("settlement.start").error(
                            after.start,
                            format!(
                                "{which} and after the end of the trough before it ({:.3} m): troughs may not overlap",
                                before.start + before.wavelength
                            ),
                        ));
                    }
                }
            }
            Some(m) => {
                let (a, b) = (m.points[0].0, m.points[m.points.len() - 1].0);
                if a < 0.0 || b > t.length() {
                    return Err(ParamError {
                        name: super::SETTLEMENT_FILE,
                        value: if a < 0.0 { a } else { b },
                        unit: "m",
                        min: 0.0,
                        max: t.length(),
                        whole: false,
                        extra: format!(" (the profile {} must lie on the track)", m.file),
                    });
                }
            }
        }
        let irr = &self.irregularity;
        if irr.lambda_min >= irr.lambda_max {
            return Err(spec("irregularity.lambda_max").error(
                irr.lambda_max,
                format!(
                    " and longer than irregularity.lambda_min = {} m",
                    irr.lambda_min
                ),
            ));
        }
        if irr.spectrum == super::Spectrum::Measured && irr.measured.is_none() {
            return Err(ParamError::text(
                super::SPECTRUM,
                "file",
                "needs the profile's CSV file, irregularity.file",
            ));
        }
        if t.contact_law != super::ContactLaw::Linear
            && self.numerics.discretization == Discretization::Modal
        {
            return Err(ParamError::text(
                super::CONTACT_LAW,
                t.contact_law.as_str(),
                "needs numerics.discretization = fe (the modal track takes the linear spring only)",
            ));
        }
        if t.rail_theory == super::RailTheory::Timoshenko
            && self.numerics.discretization == Discretization::Modal
        {
            return Err(ParamError::text(
                super::RAIL_THEORY,
                t.rail_theory.as_str(),
                "needs numerics.discretization = fe (the modal track's rail is an Euler beam)",
            ));
        }
        if t.rails == 1 && self.settlement.cross_ratio != 0.0 {
            return Err(spec("settlement.cross_ratio").error(
                self.settlement.cross_ratio,
                " and 0 with track.rails = 1 (one rail is the symmetric half of the track)".into(),
            ));
        }
        if t.rails == 2 && self.numerics.discretization == Discretization::Modal {
            return Err(spec("track.rails").error(
                2.0,
                " and 1 with numerics.discretization = modal: the modal track has one rail (use \
                 numerics.discretization = fe for two)"
                    .into(),
            ));
        }
        if self.run.probe_x > t.length() {
            return Err(spec("probe.x").error(
                self.run.probe_x,
                format!(" and on the {:.3} m track", t.length()),
            ));
        }
        for (name, modes) in [
            ("numerics.rail_modes", self.numerics.rail_modes),
            ("numerics.base_modes", self.numerics.base_modes),
        ] {
            if modes > 0 && modes < 10 {
                return Err(spec(name).error(
                    modes as f64,
                    " and either 0 (twenty rail or five base modes per slab) or at least 10".into(),
                ));
            }
        }
        if self.numerics.discretization == Discretization::Fe && t.slab_joint < 0.01 {
            return Err(spec("slab.joint").error(
                t.slab_joint,
                " and at least 0.01 m for the finite-element track (slabs that touch need \
                 numerics.discretization = modal)"
                    .into(),
            ));
        }
        if self.numerics.gamma < 0.5
            || self.numerics.beta < 0.25 * (0.5 + self.numerics.gamma).powi(2) - 1e-12
        {
            return Err(spec("numerics.beta").error(
                self.numerics.beta,
                format!(
                    " and at least (1/2 + gamma)^2 / 4 = {} for unconditional stability",
                    0.25 * (0.5 + self.numerics.gamma).powi(2)
                ),
            ));
        }
        Ok(())
    }

    /// Checks that the scenario has one rail, as the one-rail SlabTrack FMU runs it (the
    /// two-rail track runs under given wheel forces there: SlabTrackForceTwoRail,
    /// [`crate::TrackSim::new_forces`]).
    pub fn validate_one_rail(&self) -> Result<(), ParamError> {
        if self.track.rails == 1 {
            return Ok(());
        }
        Err(
            SPECS[Scenario::index_of("track.rails").expect("known parameter")].error(
                self.track.rails as f64,
                " and 1 here: SlabTrack (the wheels as contact springs) runs one rail; the \
             two-rail track runs in the force coupling, where the vehicle owns the contact \
             (SlabTrackForceTwoRail)"
                    .into(),
            ),
        )
    }

    /// [`Scenario::validate`] and, for a passage of the whole train (the monolithic run), every
    /// wheel on the track from start to stop: the trailing one at the start, the leading one when
    /// the trailing wheel has run `run.run_out` past the trough. (A co-simulation's track checks
    /// the wheel positions it is given instead.)
    ///
    /// On `track.rails = 2` the passage runs the roll car (`vehicle.model = roll`), a wheel on
    /// each rail; the vertical car, half a car on one rail, is refused there.
    pub fn validate_passage(&self) -> Result<(), ParamError> {
        self.validate()?;
        if self.track.rails == 2 && self.vehicle.model == super::VehicleModel::Vertical {
            return Err(ParamError::text(
                "vehicle.model",
                self.vehicle.model.as_str(),
                "needs track.rails = 1 (half a car on one rail); a passage on track.rails = 2 \
                 runs vehicle.model = roll, a car with a wheel on each rail",
            ));
        }
        if self.track.rails == 1 && self.vehicle.model == super::VehicleModel::Roll {
            // The roll car's left and right wheels need a rail each: the one-rail track carries
            // the vertical car only.
            return Err(ParamError::text(
                "vehicle.model",
                self.vehicle.model.as_str(),
                "needs track.rails = 2 (a rail under each side of the car); with track.rails = 1 \
                 the track carries vehicle.model = vertical only",
            ));
        }
        self.check_run_length()?;
        let t = &self.track;
        let spec = |name: &str| &SPECS[Scenario::index_of(name).expect("known parameter")];
        let v = &self.vehicle;
        let behind = v.wheel_offset(v.n_wheels() - 1);
        if v.x0 - behind < 0.0 {
            return Err(spec("vehicle.x0").error(
                v.x0,
                format!(
                    " and at least {behind:.3} m, so that the trailing wheel ({behind:.3} m behind \
                     the leading one) starts on the track"
                ),
            ));
        }
        let lead_end = v.x0 + v.speed * self.stop_time();
        if lead_end > t.length() {
            if v.x0 > t.length() {
                return Err(spec("vehicle.x0")
                    .error(v.x0, format!(" and on the {:.3} m track", t.length())));
            }
            let cars = if v.cars > 1 {
                format!(", vehicle.cars = {}", v.cars)
            } else {
                String::new()
            };
            let extra = format!(
                " and long enough for the passage: the leading wheel would reach {lead_end:.3} m, \
                 past the end of the {:.3} m track, when the trailing one ({behind:.3} m behind \
                 it{cars}) is run.run_out = {} m past the settlement, which ends at {:.3} m{}: {}",
                t.length(),
                self.run.run_out,
                self.settlement.end(),
                self.settlement_extent(),
                self.track_fix(
                    self.track_length_needed(),
                    "settlement.start, settlement.wavelength or run.run_out"
                ),
            );
            return Err(spec("slab.count").error(t.slabs as f64, extra));
        }
        Ok(())
    }

    /// The track length the passage needs, m: every trough (or the measured settlement) and
    /// the probe on the track, and the leading wheel still on it when the trailing one has run
    /// `run.run_out` past the settlement.
    pub fn track_length_needed(&self) -> f64 {
        let v = &self.vehicle;
        let lead_end = v.x0 + v.speed * self.stop_time();
        self.settlement.end().max(self.run.probe_x).max(lead_end)
    }

    /// Grows the track (`slab.count`) to the fewest slabs that hold the passage
    /// ([`Scenario::track_length_needed`]) when it does not hold it already: a track that does
    /// is left as it is, so the default scenario keeps its 24 slabs. For a scenario whose user
    /// set neither `slab.count` nor `settlement.start`; one that would need more slabs than
    /// `slab.count` may be is left for [`Scenario::validate_passage`] to refuse. Returns whether
    /// the track grew.
    pub fn fit_track(&mut self) -> bool {
        let need = self.track_length_needed();
        let t = &mut self.track;
        let (Some(slabs), true) = (slabs_for(need, t.slab_pitch()), need > t.length()) else {
            return false;
        };
        t.slabs = slabs;
        true
    }

    /// What to change when the track is shorter than `need`: the slab count that would hold
    /// it, or, when that is beyond `slab.count`'s range, the other parameters `others`.
    fn track_fix(&self, need: f64, others: &str) -> String {
        match slabs_for(need, self.track.slab_pitch()) {
            Some(n) => format!("give slab.count = {n} or more, or a smaller {others}"),
            None => format!(
                "it would take more than {} slabs (the most slab.count may be); give a smaller \
                 {others}",
                slab_count_max()
            ),
        }
    }

    /// Where the settlement lies, for a message: the first trough's start and wavelength, the
    /// number of troughs, or the measured profile.
    fn settlement_extent(&self) -> String {
        let s = &self.settlement;
        match &s.measured {
            Some(m) => format!(" (the measured settlement {})", m.file),
            None if s.troughs.is_empty() => format!(
                " (settlement.start = {} m, settlement.wavelength = {} m)",
                s.start, s.wavelength
            ),
            None => format!(" ({} troughs)", s.troughs.len() + 1),
        }
    }

    /// Distance the train runs in a passage: until the trailing wheel is `run.run_out` past the
    /// end of the zone, m (zero or less when it starts there already).
    pub fn passage_length(&self) -> f64 {
        let v = &self.vehicle;
        let trailing = v.wheel_offset(v.n_wheels() - 1);
        self.settlement.end() + self.run.run_out - (v.x0 - trailing)
    }

    /// Time steps of a passage, `passage_length / (vehicle.speed · numerics.dt)`, rounded as
    /// the solver rounds them (infinite for a train at rest).
    pub fn passage_steps(&self) -> f64 {
        if self.vehicle.speed > 0.0 {
            (self.stop_time() / self.numerics.dt).round()
        } else {
            f64::INFINITY
        }
    }

    /// A passage takes at least one and at most [`MAX_STEPS`] time steps. When it would take
    /// more, the error names the parameter that makes it long — `vehicle.speed`, unless
    /// `numerics.dt` or `run.run_out` was changed from its default and the default would do —
    /// with the value that would bring the run within the bound.
    pub fn check_run_length(&self) -> Result<(), ParamError> {
        let spec = |name: &str| &SPECS[Scenario::index_of(name).expect("known parameter")];
        let v = &self.vehicle;
        let distance = self.passage_length();
        if !(distance > 0.0 && self.passage_steps() >= 1.0) {
            let trailing = v.wheel_offset(v.n_wheels() - 1);
            return Err(spec("vehicle.x0").error(
                v.x0,
                format!(
                    " and small enough for the passage to take a time step: the trailing wheel \
                     ({trailing:.3} m behind the leading one) starts {:.3} m past the end of the \
                     trough, beyond run.run_out = {} m",
                    v.x0 - trailing - self.settlement.end(),
                    self.run.run_out
                ),
            ));
        }
        if self.passage_steps() <= MAX_STEPS {
            return Ok(());
        }
        let dt = self.numerics.dt;
        let defaults = Scenario::default();
        let fits = |s: &Scenario| s.passage_steps() <= MAX_STEPS;
        let mut with_default_dt = self.clone();
        with_default_dt.numerics.dt = defaults.numerics.dt;
        let mut with_default_run_out = self.clone();
        with_default_run_out.run.run_out = defaults.run.run_out;
        let context = format!(
            "so that the passage ({} m, until the trailing wheel is run.run_out = {} m past the \
             trough) takes at most {MAX_STEPS:e} steps",
            sig(distance),
            self.run.run_out
        );
        if dt != defaults.numerics.dt && fits(&with_default_dt) {
            let dt_min = distance / (MAX_STEPS * v.speed);
            return Err(spec("numerics.dt").error(
                dt,
                format!(
                    " and at least {} s at vehicle.speed = {} m/s, {context}",
                    sig_up(dt_min),
                    sig(v.speed)
                ),
            ));
        }
        if self.run.run_out != defaults.run.run_out && fits(&with_default_run_out) {
            let run_out_max = MAX_STEPS * dt * v.speed - (distance - self.run.run_out);
            return Err(spec("run.run_out").error(
                self.run.run_out,
                format!(
                    " and at most {} m at vehicle.speed = {} m/s and numerics.dt = {dt} s, so that \
                     the passage takes at most {MAX_STEPS:e} steps",
                    sig_down(run_out_max),
                    sig(v.speed)
                ),
            ));
        }
        let speed_min = distance / (MAX_STEPS * dt);
        Err(spec("vehicle.speed").error(
            v.speed,
            format!(
                " and at least {} m/s ({} km/h) at numerics.dt = {dt} s, {context}",
                sig_up(speed_min),
                sig_up(speed_min * 3.6)
            ),
        ))
    }

    /// The default scenario with `cars` cars, its start moved forward where the train would
    /// otherwise begin behind the track (the trailing wheel then starts at x = 0).
    pub fn with_cars(cars: usize) -> Scenario {
        let mut s = Scenario::default();
        s.vehicle.cars = cars;
        let behind = s.vehicle.wheel_offset(s.vehicle.n_wheels() - 1);
        s.vehicle.x0 = s.vehicle.x0.max(behind);
        s
    }

    /// Time at which the trailing wheel has run `run.run_out` past the end of the zone, s.
    pub fn stop_time(&self) -> f64 {
        let distance = self.passage_length();
        if self.vehicle.speed > 0.0 {
            (distance / self.vehicle.speed).max(0.0)
        } else {
            0.0
        }
    }
}

/// The largest `slab.count`.
fn slab_count_max() -> usize {
    SPECS[Scenario::index_of("slab.count").expect("known parameter")].max as usize
}

/// The fewest slabs of `pitch` that make a track of at least `need` metres, if `slab.count`
/// may be that many.
fn slabs_for(need: f64, pitch: f64) -> Option<usize> {
    let max = slab_count_max();
    if !(need.is_finite() && pitch > 0.0) || need > max as f64 * pitch {
        return None;
    }
    // The track's length is computed as slabs × pitch: the smallest count whose product
    // reaches `need`, whatever the rounding of the quotient.
    let mut n = ((need / pitch).ceil() as usize).max(1);
    while n > 1 && (n - 1) as f64 * pitch >= need {
        n -= 1;
    }
    while (n as f64) * pitch < need {
        n += 1;
    }
    (n <= max).then_some(n)
}

/// `x` with four significant digits, for messages.
pub(super) fn sig(x: f64) -> String {
    rounded(x, f64::round)
}

/// `x` rounded up to four significant digits: a smallest valid value that is valid.
pub fn sig_up(x: f64) -> String {
    rounded(x, f64::ceil)
}

/// `x` rounded down to four significant digits: a largest valid value that is valid.
pub fn sig_down(x: f64) -> String {
    rounded(x, f64::floor)
}

fn rounded(x: f64, round: fn(f64) -> f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    let exponent = x.abs().log10().floor() as i32;
    if !(-4..15).contains(&exponent) {
        // Exponent form: round the mantissa.
        let mantissa = x / 10f64.powi(exponent);
        let r = round(mantissa * 1e3) / 1e3;
        return format!("{r}e{exponent}");
    }
    let digits = (3 - exponent).max(0);
    let scale = 10f64.powi(digits);
    let r = round(x * scale) / scale;
    format!("{r:.prec$}", prec = digits as usize)
}
