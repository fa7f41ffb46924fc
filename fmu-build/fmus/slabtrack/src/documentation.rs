//! The prose of the FMUs' `documentation/index.html`: the conventions, the start state and the
//! step of each variant. The page's variable table is generated from the variable table
//! ([`slabtrack_fmi_export::description::documentation`]).

use crate::config::Config;
use slabtrack_fmi_export::wheels::Coupling;

/// The conventions section of `documentation/index.html` for `config` (the variable table
/// follows it, generated from [`crate::variables`](mod@crate::variables)).
pub fn conventions(config: &Config) -> String {
    if config.coupling == Coupling::Force {
        return format!(
            "<h2>Conventions</h2>\n<p>Displacements and velocities positive downward, forces positive in compression, SI \
             units, x along the track. N = {} wheels. This is the force coupling: the vehicle owns the wheel-rail contact. \
             <code>wheel[k].F</code> (input) is the force wheel k puts on the rail, held over a communication step; the \
             outputs <code>wheel[k].rail_z</code> and <code>wheel[k].rail_vz</code> are the running surface's height and \
             velocity under the wheel where the last step ended (of the state: no direct feedthrough), measured from the \
             static start under <code>rail_z.reference = start</code> (default). <code>wheel[i].compliance[j]</code> is \
             d rail_z<sub>i</sub> / d F<sub>j</sub> of the last step (exact for a step of one internal step), also given by \
             the directional derivatives; in Initialization Mode the static compliance.</p>\n\
             <h2>Start state</h2>\n<p>In Initialization Mode the track solves its static equilibrium under the forces it \
             is given at the wheel positions it is given and sets it moving at <code>vehicle.speed</code>. A tensile force \
             is applied as given and reported once per wheel as a Warning. <code>numerics.discretization = modal</code> is \
             refused.</p>\n{}",
            config.wheels,
            if config.rails == 2 {
                "<h2>Two rails</h2>\n<p>Wheel k runs on the rail <code>wheel[k].rail</code> names (0 left, 1 right; \
                 by default by wheel order, the left rail for odd k and the right for even k), a fixed parameter: a \
                 vehicle that numbers its wheels otherwise sets each wheel's rail.</p>\n"
            } else {
                ""
            }
        );
    }
    format!(
        "<h2>Conventions</h2>\n<p>Displacements positive downward, forces positive in compression, SI units, x along \
         the track. This FMU has N = {} wheels (<code>slabtrack fmu build --wheels N</code>).</p>\n\
         <p>Inside a communication step the track substeps uniformly with Δt ≤ <code>numerics.dt</code>; wheel k \
         moves as x(τ) = x<sub>n</sub> + v<sub>x</sub> τ (v<sub>x</sub>: secant of the x inputs between the last two \
         communication points, <code>vehicle.speed</code> before the first step) and z(τ) = z<sub>n</sub> + vz<sub>n</sub> τ. \
         After the step the current kinematics are the extrapolated end values until new inputs are set.</p>\n\
         <p><code>wheel[k].rail_z</code> = u<sub>r</sub>(x) + r(x) (the rail's deflection plus the irregularity) and \
         <code>wheel[k].F</code> = F<sub>c</sub>(z − δ<sub>k</sub> − rail_z) (the contact law of <code>track.contact_law</code>: \
         K<sub>H</sub> max(0, d) or Hertz's C<sub>H</sub> max(0, d)<sup>3/2</sup>) are evaluated from the current kinematics on the current track state: F depends directly on \
         <code>wheel[k].z</code> and <code>wheel[k].x</code>. Sample outputs after setting the inputs of the same \
         communication point to see F consistent with the new z.</p>\n\
         <h2>Start state</h2>\n<p><code>initialization = static_load</code> (default): in Initialization Mode the track \
         solves its static equilibrium under gravity with wheel k pressing on the rail at <code>wheel[k].x</code> with the \
         load P<sub>k</sub> = <code>wheel[k].static_load</code> (default 76 027.5 N, the default RailVehicle's \
         <code>vehicle.static_wheel_load</code>); <code>wheel[k].z</code> is not used, <code>wheel[k].rail_z</code> is the rail \
         displacement of that equilibrium and <code>wheel[k].F</code> = P<sub>k</sub> until the first step. At the first \
         doStep each wheel's offset δ<sub>k</sub> = z<sub>k</sub> − (rail_z + d(P<sub>k</sub>)) (d(P) the law's compression under P) \
         is fixed from the z the step starts from, and the contact law is F = F<sub>c</sub>(z − δ<sub>k</sub> − \
         rail_z) from then on. The start is therefore the static equilibrium in one pass, whatever order an \
         importer exchanges values in, for any vehicle equilibrated on a rigid rail with these wheel loads (RailVehicle \
         does so with its own <code>initialization = static_load</code>). <code>initialization = coupled</code>: the \
         equilibrium with each wheel a Hertz spring pressed to its <code>wheel[k].z</code>, for a master that iterates the \
         coupled initialization (<code>slabtrack cosim</code> sets it on both FMUs).</p>\n\
         <p>FMU states (get/set/serialize) repeat a step bit for \
         bit. <code>resources/scenario.toml</code> holds the default scenario (the parameters' start values).</p>\n",
        config.wheels
    )
}
