//! The prose of the FMUs' `documentation/index.html`: the conventions, the start and the roll
//! car of each variant. The page's variable table is generated from the variable table
//! ([`slabtrack_fmi_export::description::documentation`]).

use crate::config::Config;
use slabtrack_fmi_export::wheels::Coupling;

/// The FMU documentation's conventions section for `config`.
fn conventions(config: &Config) -> String {
    if config.coupling == Coupling::Force {
        return format!(
            "<h2>Conventions</h2>\n<p>Displacements positive downward, forces positive in compression, SI units. {} car(s), \
             N = {} wheels. This is the force coupling: the vehicle owns the wheel-rail contact. It takes the running \
             surface's height <code>wheel[k].rail_z</code> and velocity <code>wheel[k].rail_vz</code> under each wheel and \
             outputs <code>wheel[k].F</code>, its contact law (<code>contact.law</code>: linear or Hertz) for wheel z - \
             rail_z, 0 off the rail (direct feedthrough from rail_z). Inside a step the rail moves as rail_z + rail_vz t \
             (<code>input.timing = start</code>) or linearly to the inputs (<code>end</code>), the wheels integrated on \
             their contact implicitly. Until the first step <code>wheel[k].F</code> is the static wheel load; at the first \
             step the wheels are seated on the rail they are given.</p>\n",
            config.cars(),
            config.wheels
        );
    }
    format!(
        "<h2>Conventions</h2>\n<p>Displacements positive downward, forces positive in compression, SI units. {} car(s), \
         N = {} wheels (fixed when packaged). The forces <code>wheel[k].F</code> are held constant over a communication \
         step. In Initialization Mode the wheels are seated on their Hertz springs (static equilibrium under gravity) \
         over a rigid rail with <code>initialization = static_load</code> (default; for SlabTrack's \
         <code>initialization = static_load</code>, which takes the rail's sag into per-wheel offsets, so the pair \
         starts in static equilibrium in one pass of any importer) or over <code>wheel[k].rail_z</code> with \
         <code>initialization = coupled</code> (for a master that iterates the coupled initialization; \
         <code>slabtrack cosim</code> sets it). <code>vehicle.static_wheel_load</code> is each wheel's static load for the \
         parameters, the value for SlabTrack's <code>wheel[k].static_load</code>; if a force at the first step differs \
         from it by more than 1e-6 of it, the step returns Warning naming both values. Wheel positions follow the constant speed: x = vehicle.x0 + vehicle.speed · \
         (t − t<sub>start</sub>) − offset<sub>k</sub>. No output depends directly on an input.</p>\n",
        config.cars(),
        config.wheels
    )
}

/// The prose of `documentation/index.html` for `config` (the variable table follows it,
/// generated from [`crate::variables`](mod@crate::variables)).
pub fn page(config: &Config) -> String {
    let roll = if config.roll() {
        "<h2>The roll car</h2>\n<p>Packaged with <code>vehicle = \"roll\"</code>: the full car with carbody, bogie and \
         wheelset roll (17 degrees of freedom per car), 8 wheels per car, per wheelset front to rear the left wheel \
         then the right (wheel[2j+1] on the left rail, wheel[2j+2] on the right); each FMI 3 terminal names its \
         wheel's rail. Roll is positive left side down (<code>carbody.roll</code>, <code>bogie[i].roll</code>). \
         Equal left and right forces move it as the vertical car.</p>\n"
    } else {
        ""
    };
    format!("{}{roll}", conventions(config))
}
