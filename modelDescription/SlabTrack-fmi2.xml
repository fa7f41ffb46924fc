<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SlabTrack" guid="{a386e959-1cf8-f054-098f-08978e422cf3}" description="CRTS I slab track on a Kelvin subgrade with an uneven settlement (contact / gapped / partial), exchanging wheel kinematics for wheel-rail forces" version="0.1.0" generationTool="slabtrack-fmi-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SlabTrack" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="N.m2">
      <BaseUnit kg="1" m="3" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s/m2">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N/m2">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="MPa" factor="1e-6"/>
    </Unit>
    <Unit name="kg.m">
      <BaseUnit kg="1" m="1"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="RailTheory">
      <Enumeration>
        <Item name="euler" value="1" description="Euler-Bernoulli beam (the paper's)"/>
        <Item name="timoshenko" value="2" description="Timoshenko beam: shear rail.shear_coefficient x rail.GA, rotary inertia rail.rotary_inertia"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ContactLaw">
      <Enumeration>
        <Item name="linear" value="1" description="The linear spring contact.stiffness (the paper's)"/>
        <Item name="hertz-conical" value="2" description="Hertz, P = (d/G)^1.5, G = 4.57 R^-0.149 1e-8 m/N^(2/3) (conical tread)"/>
        <Item name="hertz-worn" value="3" description="Hertz, P = (d/G)^1.5, G = 3.86 R^-0.115 1e-8 m/N^(2/3) (worn tread)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Spectrum">
      <Enumeration>
        <Item name="none" value="1" description="A smooth rail"/>
        <Item name="cn-hsr" value="2" description="Chinese high-speed ballastless track spectrum, vertical profile"/>
        <Item name="de-low" value="3" description="German high-speed spectrum, low interference"/>
        <Item name="de-high" value="4" description="German high-speed spectrum, high interference"/>
        <Item name="file" value="5" description="The measured profile packaged with this FMU (slabtrack fmu build --irregularity FILE.csv); refused by an FMU packaged without one"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Discretization">
      <Enumeration>
        <Item name="fe" value="1" description="Hermite finite elements: cost per step linear in the track's length"/>
        <Item name="modal" value="2" description="The paper's modal superposition, the reference"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Initialization">
      <Enumeration>
        <Item name="static_load" value="1" description="Static equilibrium under wheel[k].static_load; F(0) = static load in one pass"/>
        <Item name="coupled" value="2" description="Static equilibrium with the wheels pressed to their z (iterating masters)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="InputTiming">
      <Enumeration>
        <Item name="start" value="1" description="Inputs hold at the communication point; z is extrapolated with vz"/>
        <Item name="end" value="2" description="Inputs are the wheel kinematics at the end of the step"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Pattern">
      <Enumeration>
        <Item name="contact" value="1" description="Bilateral support measured from the settled surface"/>
        <Item name="gapped" value="2" description="No support over the settlement zone"/>
        <Item name="partial" value="3" description="Unilateral support, the trial-iterate contact algorithm"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes and informational messages"/>
    <Category name="logStatusWarning" description="Calls that returned Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned Discard"/>
    <Category name="logStatusError" description="Calls that returned Error"/>
    <Category name="logStatusFatal" description="Calls that returned Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.8445" stepSize="0.0005"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="zone.contact_ratio" valueReference="1" description="Share of the settlement length where the base bears on the subgrade" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="zone.support_force" valueReference="2" description="Subgrade reaction inside the settlement zone" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="zone.max_gap" valueReference="3" description="Largest gap between base and settled subgrade" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="probe.rail.z" valueReference="4" description="Rail displacement at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="probe.rail.v" valueReference="5" description="Rail velocity at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.rail.a" valueReference="6" description="Rail acceleration at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="probe.slab.z" valueReference="7" description="Slab displacement at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="probe.slab.v" valueReference="8" description="Slab velocity at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.slab.a" valueReference="9" description="Slab acceleration at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="probe.base.z" valueReference="10" description="Concrete base displacement at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="probe.base.v" valueReference="11" description="Concrete base velocity at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.base.a" valueReference="12" description="Concrete base acceleration at probe.x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="solver.iterations" valueReference="13" description="Contact iterations used in the last communication step (most of any internal step)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="probe.subgrade.stress" valueReference="14" description="Stress at the base-subgrade interface at probe.x (compression positive; the Kelvin law over the base width, switched by the pattern inside the zone)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="zone.subgrade_stress_max" valueReference="15" description="Largest stress at the base-subgrade interface over the settlement zone's contact points" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="zone.rail_z_max" valueReference="16" description="Largest rail displacement over the settlement zone's contact points" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="zone.slab_z_max" valueReference="17" description="Largest slab displacement over the settlement zone's contact points" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="zone.base_z_max" valueReference="18" description="Largest base displacement over the settlement zone's contact points" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.rail_stress_max" valueReference="19" description="Largest extreme-fibre bending stress of the rail, |M| over the head's or the foot's section modulus" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="track.rail_stress_max_x" valueReference="20" description="Where track.rail_stress_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.fastener_force_max" valueReference="21" description="Largest fastener (pad) force in compression" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="track.fastener_force_max_x" valueReference="22" description="Where track.fastener_force_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.fastener_tension_max" valueReference="23" description="Largest fastener force in tension (pulling the rail up against the clips), 0 when none" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="track.fastener_tension_max_x" valueReference="24" description="Where track.fastener_tension_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.slab_stress_max" valueReference="25" description="Largest extreme-fibre bending stress of the slabs, |M| b h2 / 6" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="track.slab_stress_max_x" valueReference="26" description="Where track.slab_stress_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.base_stress_max" valueReference="27" description="Largest extreme-fibre bending stress of the concrete base, |M| b h2 / 6" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="track.base_stress_max_x" valueReference="28" description="Where track.base_stress_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.mortar_pressure_max" valueReference="29" description="Largest CA mortar pressure in compression" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="track.mortar_pressure_max_x" valueReference="30" description="Where track.mortar_pressure_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="track.mortar_tension_max" valueReference="31" description="Largest CA mortar stress in tension (the layers bonded), 0 when none" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="track.mortar_tension_max_x" valueReference="32" description="Where track.mortar_tension_max is" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="zone.void_length" valueReference="33" description="Longest stretch of the settlement zone where the base hangs above the settled surface unsupported" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="zone.void_gap" valueReference="34" description="Largest gap between the unsupported base and the settled surface" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.rail_stress_max" valueReference="35" description="Largest extreme-fibre bending stress of the rail, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.rail_stress_max_x" valueReference="36" description="Where static.track.rail_stress_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.fastener_force_max" valueReference="37" description="Largest fastener force in compression, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.fastener_force_max_x" valueReference="38" description="Where static.track.fastener_force_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.fastener_tension_max" valueReference="39" description="Largest fastener force in tension, 0 when none, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.fastener_tension_max_x" valueReference="40" description="Where static.track.fastener_tension_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.slab_stress_max" valueReference="41" description="Largest extreme-fibre bending stress of the slabs, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.slab_stress_max_x" valueReference="42" description="Where static.track.slab_stress_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.base_stress_max" valueReference="43" description="Largest extreme-fibre bending stress of the concrete base, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.base_stress_max_x" valueReference="44" description="Where static.track.base_stress_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.mortar_pressure_max" valueReference="45" description="Largest CA mortar pressure in compression, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.mortar_pressure_max_x" valueReference="46" description="Where static.track.mortar_pressure_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.mortar_tension_max" valueReference="47" description="Largest CA mortar stress in tension, 0 when none, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="MPa"/>
    </ScalarVariable>
    <ScalarVariable name="static.track.mortar_tension_max_x" valueReference="48" description="Where static.track.mortar_tension_max is, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.zone.void_length" valueReference="49" description="Longest unsupported stretch of the settlement zone, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="static.zone.void_gap" valueReference="50" description="Largest gap under the unsupported base, at rest under gravity alone" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="envelope.file" valueReference="91" description="Where to write envelope.csv, the envelopes along the track over the run (each moment, the mortar pressure, the fastener forces and the gap at every node or zone point, least, largest and static), at terminate: a path, relative to the importer's working directory; empty (default): none. Finite elements only (numerics.discretization = fe); on two rails each band over both rails or both edges, the slab's and the base's moments the full section's" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="rail.theory" valueReference="92" description="The rail's beam theory: euler / timoshenko (numerics.discretization = fe)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="RailTheory" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="contact.law" valueReference="94" description="Wheel-rail contact law: linear / hertz-conical / hertz-worn (R = contact.wheel_radius)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ContactLaw" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity.spectrum" valueReference="95" description="The rail's vertical irregularity, sampled with irregularity.seed over irregularity.lambda_min to lambda_max: none / cn-hsr / de-low / de-high" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Spectrum" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.discretization" valueReference="96" description="How rail, slabs and base are discretized: fe / modal (default fe)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Discretization" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="initialization" valueReference="97" description="Start state: static_load (default; the static equilibrium under wheel[k].static_load at the given wheel x, each wheel's z offset taken at the first step so that F(0) is the static load in any importer) or coupled (the equilibrium with the wheels pressed to their z inputs, for a master that iterates the coupled initialization; slabtrack cosim sets it)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Initialization" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="input.timing" valueReference="98" description="When the wheel inputs set before a step hold: start (the FMI reading, default; for Jacobi coupling) or end (end-of-step values, as a Gauss-Seidel or iterative master passes them after stepping the vehicle)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="InputTiming" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.pattern" valueReference="99" description="Support pattern in the settlement zone: contact / gapped / partial (default partial)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Pattern" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.speed" valueReference="113" description="Constant running speed. Default 83.333 (300 km/h); the track uses it to advance the wheels within a first step." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="83.33333333333333" min="0.0" max="150.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.EI" valueReference="115" description="Rail bending stiffness, CHN60. Default 6.625e6 (Zhai et al. 2004)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m2" start="6625000.0" min="100000.0" max="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.mass" valueReference="116" description="Rail mass per metre, CHN60. Default 60.64 (Zhai et al. 2004)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" start="60.64" min="10.0" max="200.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact.stiffness" valueReference="117" description="Linear Hertz wheel-rail stiffness K_H. Default 1.2e9 (Zhai, R = 0.46 m, P0 = 70-76 kN)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="1200000000.0" min="10000000.0" max="100000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.stiffness" valueReference="118" description="Fastener (pad) stiffness K_rs. Default 4.0e7 (CRTS I line, Shock and Vibration 2020)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="40000000.0" min="100000.0" max="10000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.damping" valueReference="119" description="Fastener damping C_rs. Default 5.2e4 (CRTS I line, Shock and Vibration 2020)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="52000.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.spacing" valueReference="120" description="Fastener spacing. Default 0.629." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.629" min="0.3" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.per_slab" valueReference="121" description="Fasteners per slab. Default 8." causality="parameter" variability="fixed" initial="exact">
      <Integer start="8" min="1" max="16"/>
    </ScalarVariable>
    <ScalarVariable name="slab.count" valueReference="122" description="Number of slabs; the track (rail, base) is count x (length + joint) long. Default 24." causality="parameter" variability="fixed" initial="exact">
      <Integer start="24" min="3" max="200"/>
    </ScalarVariable>
    <ScalarVariable name="slab.length" valueReference="123" description="Slab length, CRTS I P4962. Default 4.962." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="4.962" min="1.0" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="slab.width" valueReference="124" description="Slab width carried per rail: half of the 2.4 m slab, with track.rails = 2 as well (the two-rail slab is twice this wide). Default 1.2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.2" min="0.2" max="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="slab.thickness" valueReference="125" description="Slab thickness. Default 0.19 (CRTS I)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.19" min="0.05" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="slab.E" valueReference="126" description="Slab Young's modulus. Default 3.6e10 (Shock and Vibration 2020)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="MPa" start="36000000000.0" min="1000000000.0" max="100000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="slab.density" valueReference="127" description="Slab density. Default 2500." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="2500.0" min="1000.0" max="5000.0"/>
    </ScalarVariable>
    <ScalarVariable name="slab.joint" valueReference="128" description="Joint between slabs. Default 0.07." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.07" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="mortar.stiffness" valueReference="129" description="CA mortar stiffness per metre k_sh. Default 1.0e9 (estimate, 900 MN/m3 x 1.2 m)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m2" start="1000000000.0" min="1000000.0" max="100000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="mortar.damping" valueReference="130" description="CA mortar damping per metre c_sh. Default 8.0e4 (estimate)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m2" start="80000.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="base.width" valueReference="131" description="Concrete base width carried per rail: half of the base, with track.rails = 2 as well (the two-rail base is twice this wide). Default 1.5 (estimate, CRTS I base 3.0 m)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.5" min="0.2" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="base.thickness" valueReference="132" description="Concrete base thickness. Default 0.30 (estimate)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.3" min="0.05" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="base.E" valueReference="133" description="Concrete base Young's modulus. Default 3.25e10 (C40)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="MPa" start="32500000000.0" min="1000000000.0" max="100000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="base.density" valueReference="134" description="Concrete base density. Default 2500." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="2500.0" min="1000.0" max="5000.0"/>
    </ScalarVariable>
    <ScalarVariable name="subgrade.stiffness" valueReference="135" description="Subgrade stiffness per metre k_g. Default 2.85e8 (estimate, K30 = 190 MPa/m x 1.5 m)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m2" start="285000000.0" min="1000000.0" max="100000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="subgrade.damping" valueReference="136" description="Subgrade damping per metre c_g. Default 1.0e5 (estimate)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m2" start="100000.0" min="0.0" max="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.wavelength" valueReference="137" description="Wavelength L of the cosine trough. Default 5." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5.0" min="0.5" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.depth" valueReference="138" description="Depth H of the trough (its maximum, not the half-amplitude). Default 0.015." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" start="0.015" min="0.0" max="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.start" valueReference="139" description="Start x0 of the trough. Default 57.5 (zone centred at 60 m)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="57.5" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.dt" valueReference="140" description="Internal time step. Default 5e-4 (converged to 0.5 % in the peak wheel force)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0005" min="1e-6" max="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.beta" valueReference="141" description="Newmark beta. Default 0.25 (average acceleration)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.25" min="0.0" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.gamma" valueReference="142" description="Newmark gamma. Default 0.5." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.5" min="0.5" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.elements_per_bay" valueReference="143" description="Finite elements between neighbouring fasteners (discretization fe). Default 2." causality="parameter" variability="fixed" initial="exact">
      <Integer start="2" min="1" max="8"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.rail_modes" valueReference="144" description="Rail modes (discretization modal); 0: twenty per slab (480 on 24 slabs). Default 0." causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="4000"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.base_modes" valueReference="145" description="Base modes (discretization modal); 0: five per slab (120 on 24 slabs). Default 0." causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="4000"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.slab_modes" valueReference="146" description="Flexible modes per slab besides its two rigid-body modes. Default 4." causality="parameter" variability="fixed" initial="exact">
      <Integer start="4" min="0" max="12"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.zone_spacing" valueReference="147" description="Spacing of the subgrade contact points in the zone. Default 0.05." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" start="0.05" min="0.005" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.tolerance" valueReference="148" description="Contact tolerance e on the zone displacement change between iterations. Default 1e-9." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" start="1e-9" min="1e-15" max="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.max_iterations" valueReference="149" description="Most contact iterations per time step. Default 50." causality="parameter" variability="fixed" initial="exact">
      <Integer start="50" min="1" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.warm_start" valueReference="150" description="1: start each step from the previous contact set; 0: from a no-contact trial (paper). Default 1." causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="probe.x" valueReference="151" description="Position of the rail/slab/base probe. Default 60 (zone centre)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="60.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact.wheel_radius" valueReference="152" description="Wheel radius R of the Hertz contact laws, G = 4.57 R^-0.149 x 1e-8 (conical) or 3.86 R^-0.115 x 1e-8 m/N^(2/3) (worn; Zhai). Default 0.46 (CRH3)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.46" min="0.2" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity.seed" valueReference="153" description="Seed of the random phases of the sampled irregularity (the same seed, the same rail). Default 1." causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity.lambda_min" valueReference="154" description="Shortest wavelength of the sampled irregularity. Default 2 (the spectra's lower end of validity)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="2.0" min="0.5" max="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity.lambda_max" valueReference="155" description="Longest wavelength of the sampled irregularity. Default 120." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="120.0" min="2.0" max="500.0"/>
    </ScalarVariable>
    <ScalarVariable name="irregularity.lead_in" valueReference="156" description="Distance over which the irregularity rises (cosine taper) ahead of the leading wheel's start position, the rail smooth under the train at the start. Default 10." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="10.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.section_modulus_head" valueReference="168" description="Elastic section modulus of the rail to the top of its head, I / distance of the head's top from the neutral axis, CHN60. Default 3.394e-4 (339.4 cm3, the CHN60 section table of TB/T 2344; not checked against the standard's text here)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" start="0.0003394" min="1e-5" max="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="rail.section_modulus_foot" valueReference="169" description="Elastic section modulus of the rail to the bottom of its foot, CHN60. Default 3.960e-4 (396.0 cm3, the CHN60 section table of TB/T 2344; not checked against the standard's text here)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" start="0.000396" min="1e-5" max="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="track.rails" valueReference="175" description="Number of rails: 1, half the track (the symmetric half of the cross-section), or 2, a left and a right rail on the full-width slab and base, which roll as well (discretization fe). Default 1." causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="track.rail_spacing" valueReference="176" description="Lateral distance between the two rails' wheel contact points. Default 1.5 (standard gauge 1.435 m plus the rail head, EN 13848-1 and Zhai 2009); the roll car's wheels are as far apart." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.5" min="1.0" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="slab.poisson" valueReference="177" description="Slab Poisson's ratio; the slab's torsion takes G = E / (2 (1 + nu)). Default 0.2 (uncracked concrete, EN 1992-1-1 3.1.3)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.2" min="0.0" max="0.49"/>
    </ScalarVariable>
    <ScalarVariable name="base.poisson" valueReference="178" description="Concrete base Poisson's ratio; the base's torsion takes G = E / (2 (1 + nu)). Default 0.2 (uncracked concrete, EN 1992-1-1 3.1.3)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.2" min="0.0" max="0.49"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.zone_points_across" valueReference="179" description="Subgrade contact points across the base's width at each zone point along it, with track.rails = 2 (Gauss-Legendre: exact for the layer's bounce and roll stiffness when all bear). Default 8 (a one-sided trough's peaks within 0.3 % of 16 points': docs/results.md)." causality="parameter" variability="fixed" initial="exact">
      <Integer start="8" min="2" max="16"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.cross_ratio" valueReference="180" description="How the settlement varies across the width with track.rails = 2: at y (left positive) it is s(x) (1 + ratio y / base.width), linear across, the left edge (1 + ratio) s, the right edge (1 - ratio) s; 1: a one-sided trough, all under the left edge. Default 0 (the same across)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.shear_coefficient" valueReference="181" description="Shear coefficient kappa of the rail section in vertical bending, with rail.theory = timoshenko. Default 0.4 (the value Thompson 2009, Railway Noise and Vibration, gives for a UIC 60 rail; not checked against the book here)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.4" min="0.1" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.GA" valueReference="182" description="Shear stiffness G A of the rail section (without kappa), with rail.theory = timoshenko. Default 6.13e8: G = E / (2 (1 + nu)) = 7.92e10 Pa for steel (E = 2.06e11 Pa, nu = 0.3) times A = 77.45 cm2 (CHN60, GB 2585; the area not checked against the standard here)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="613000000.0" min="10000000.0" max="10000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.rotary_inertia" valueReference="183" description="Rotary inertia per metre rho I of the rail section, with rail.theory = timoshenko. Default 0.2525: rho = 7850 kg/m3 times I = 3217 cm4 (CHN60, GB 2585, consistent with rail.EI = 6.625e6 and E = 2.06e11; not checked against the standard here)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m" start="0.2525" min="0.0" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].x" valueReference="10000" description="Longitudinal position of wheel 1 on the track (0 to its length, slab.count x (slab.length + slab.joint))" causality="input" variability="continuous">
      <Real unit="m" start="22.0" min="0.0" nominal="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].z" valueReference="10001" description="Vertical displacement of wheel 1 (positive downward, at most 1 m either way)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.000807355052151187" min="-1.0" max="1.0" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].vz" valueReference="10002" description="Vertical velocity of wheel 1 (extrapolates z inside a step; at most 150 m/s either way)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-150.0" max="150.0" nominal="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].F" valueReference="10003" description="Wheel-rail contact force of wheel 1 (positive in compression; the contact pushes only, so never below 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN" min="0.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].rail_z" valueReference="10004" description="Rail displacement under wheel 1 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].static_load" valueReference="10005" description="Static load of wheel 1 (initialization = static_load): the default vehicle's, RailVehicle's output vehicle.static_wheel_load for its parameters" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="76027.5" min="0.0" max="100000000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].x" valueReference="10010" description="Longitudinal position of wheel 2 on the track (0 to its length, slab.count x (slab.length + slab.joint))" causality="input" variability="continuous">
      <Real unit="m" start="19.5" min="0.0" nominal="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].z" valueReference="10011" description="Vertical displacement of wheel 2 (positive downward, at most 1 m either way)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.000807355052151187" min="-1.0" max="1.0" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].vz" valueReference="10012" description="Vertical velocity of wheel 2 (extrapolates z inside a step; at most 150 m/s either way)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-150.0" max="150.0" nominal="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].F" valueReference="10013" description="Wheel-rail contact force of wheel 2 (positive in compression; the contact pushes only, so never below 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN" min="0.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].rail_z" valueReference="10014" description="Rail displacement under wheel 2 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].static_load" valueReference="10015" description="Static load of wheel 2 (initialization = static_load): the default vehicle's, RailVehicle's output vehicle.static_wheel_load for its parameters" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="76027.5" min="0.0" max="100000000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].x" valueReference="10020" description="Longitudinal position of wheel 3 on the track (0 to its length, slab.count x (slab.length + slab.joint))" causality="input" variability="continuous">
      <Real unit="m" start="4.625" min="0.0" nominal="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].z" valueReference="10021" description="Vertical displacement of wheel 3 (positive downward, at most 1 m either way)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.000807355052151187" min="-1.0" max="1.0" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].vz" valueReference="10022" description="Vertical velocity of wheel 3 (extrapolates z inside a step; at most 150 m/s either way)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-150.0" max="150.0" nominal="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].F" valueReference="10023" description="Wheel-rail contact force of wheel 3 (positive in compression; the contact pushes only, so never below 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN" min="0.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].rail_z" valueReference="10024" description="Rail displacement under wheel 3 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].static_load" valueReference="10025" description="Static load of wheel 3 (initialization = static_load): the default vehicle's, RailVehicle's output vehicle.static_wheel_load for its parameters" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="76027.5" min="0.0" max="100000000000.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].x" valueReference="10030" description="Longitudinal position of wheel 4 on the track (0 to its length, slab.count x (slab.length + slab.joint))" causality="input" variability="continuous">
      <Real unit="m" start="2.125" min="0.0" nominal="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].z" valueReference="10031" description="Vertical displacement of wheel 4 (positive downward, at most 1 m either way)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.000807355052151187" min="-1.0" max="1.0" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].vz" valueReference="10032" description="Vertical velocity of wheel 4 (extrapolates z inside a step; at most 150 m/s either way)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-150.0" max="150.0" nominal="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].F" valueReference="10033" description="Wheel-rail contact force of wheel 4 (positive in compression; the contact pushes only, so never below 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN" min="0.0" nominal="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].rail_z" valueReference="10034" description="Rail displacement under wheel 4 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].static_load" valueReference="10035" description="Static load of wheel 4 (initialization = static_load): the default vehicle's, RailVehicle's output vehicle.static_wheel_load for its parameters" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="76027.5" min="0.0" max="100000000000.0" nominal="100000.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="117" dependencies="114 115"/>
      <Unknown index="118" dependencies="114"/>
      <Unknown index="123" dependencies="120 121"/>
      <Unknown index="124" dependencies="120"/>
      <Unknown index="129" dependencies="126 127"/>
      <Unknown index="130" dependencies="126"/>
      <Unknown index="135" dependencies="132 133"/>
      <Unknown index="136" dependencies="132"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
