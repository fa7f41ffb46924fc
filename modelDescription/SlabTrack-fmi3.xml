<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SlabTrack" instantiationToken="{cbc48c96-6fd4-1066-4f58-305954b7a473}" description="CRTS I slab track on a Kelvin subgrade with an uneven settlement (contact / gapped / partial), exchanging wheel kinematics for wheel-rail forces" version="0.1.0" generationTool="slabtrack-fmi 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="SlabTrack" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N·m²">
      <BaseUnit kg="1" m="3" s="-2"/>
    </Unit>
    <Unit name="N·s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Pattern">
      <Item name="contact" value="1" description="Bilateral support measured from the settled surface"/>
      <Item name="gapped" value="2" description="No support over the settlement zone"/>
      <Item name="partial" value="3" description="Unilateral support, the trial-iterate contact algorithm"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes and informational messages"/>
    <Category name="logStatusWarning" description="Calls that returned Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned Discard"/>
    <Category name="logStatusError" description="Calls that returned Error"/>
    <Category name="logStatusFatal" description="Calls that returned Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.1" stepSize="0.0001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="zone.contact_ratio" valueReference="1" description="Share of the settlement length where the base bears on the subgrade" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="zone.support_force" valueReference="2" description="Subgrade reaction inside the settlement zone" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="zone.max_gap" valueReference="3" description="Largest gap between base and settled subgrade" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe.rail.z" valueReference="4" description="Rail displacement at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe.rail.v" valueReference="5" description="Rail velocity at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="probe.rail.a" valueReference="6" description="Rail acceleration at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="probe.slab.z" valueReference="7" description="Slab displacement at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe.slab.v" valueReference="8" description="Slab velocity at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="probe.slab.a" valueReference="9" description="Slab acceleration at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="probe.base.z" valueReference="10" description="Concrete base displacement at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe.base.v" valueReference="11" description="Concrete base velocity at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="probe.base.a" valueReference="12" description="Concrete base acceleration at run.probe_x" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Int32 name="solver.iterations" valueReference="13" description="Contact iterations used in the last communication step (most of any internal step)" causality="output" variability="discrete" initial="calculated"/>
    <Enumeration name="settlement.pattern" valueReference="99" description="Support pattern in the settlement zone: contact / gapped / partial (default partial)" causality="parameter" variability="fixed" initial="exact" declaredType="Pattern" start="3"/>
    <Float64 name="vehicle.speed" valueReference="100" description="Train speed (default 300 km/h; paper validates at 292 km/h)" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="83.33333333333333" min="0.0" max="150.0"/>
    <Float64 name="contact.kh" valueReference="103" description="Linear Hertz stiffness K_H (default 1.2e9 N/m; Zhai)" causality="parameter" variability="fixed" initial="exact" unit="N/m" start="1200000000.0" min="1000000.0" max="100000000000.0"/>
    <Float64 name="rail.EI" valueReference="104" description="Rail bending stiffness, CHN60 (default 6.625e6 N·m²; Zhai et al. 2004)" causality="parameter" variability="fixed" initial="exact" unit="N·m²" start="6625000.0" min="100000.0" max="100000000.0"/>
    <Float64 name="rail.m" valueReference="105" description="Rail mass per length, CHN60 (default 60.64 kg/m; Zhai et al. 2004)" causality="parameter" variability="fixed" initial="exact" unit="kg/m" start="60.64" min="1.0" max="1000.0"/>
    <Float64 name="fastener.k" valueReference="106" description="Fastener stiffness K_rs (default 4.0e7 N/m; SV 2020)" causality="parameter" variability="fixed" initial="exact" unit="N/m" start="40000000.0" min="100000.0" max="10000000000.0"/>
    <Float64 name="fastener.c" valueReference="107" description="Fastener damping C_rs (default 5.2e4 N·s/m; SV 2020)" causality="parameter" variability="fixed" initial="exact" unit="N·s/m" start="52000.0" min="0.0" max="10000000.0"/>
    <Float64 name="fastener.spacing" valueReference="108" description="Fastener spacing (default 0.629 m)" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.629" min="0.1" max="2.0"/>
    <Float64 name="settlement.wavelength" valueReference="109" description="Settlement wavelength L (default 5 m)" causality="parameter" variability="fixed" initial="exact" unit="m" start="5.0" min="0.5" max="50.0"/>
    <Float64 name="settlement.depth" valueReference="110" description="Settlement depth H, the maximum of the trough (default 15 mm)" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.015" min="0.0" max="0.2"/>
    <Float64 name="settlement.start" valueReference="111" description="Start x_0 of the trough (default 57.5 m: centred at 60 m)" causality="parameter" variability="fixed" initial="exact" unit="m" start="57.5" min="0.0" max="120.0"/>
    <Float64 name="numerics.dt" valueReference="112" description="Newmark time step (default 1e-4 s)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.0001" min="1e-6" max="0.01"/>
    <Float64 name="run.probe_x" valueReference="113" description="Position of the probes (default 60 m)" causality="parameter" variability="fixed" initial="exact" unit="m" start="60.0" min="0.0" max="120.768"/>
    <Float64 name="wheel[1].x" valueReference="10000" description="Longitudinal position of wheel 1 on the track" causality="input" variability="continuous" unit="m" start="22.0"/>
    <Float64 name="wheel[1].z" valueReference="10001" description="Vertical displacement of wheel 1 (positive downward)" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="wheel[1].vz" valueReference="10002" description="Vertical velocity of wheel 1 (extrapolates z inside a step)" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="wheel[1].F" valueReference="10003" description="Wheel-rail contact force of wheel 1 (positive in compression)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="wheel[1].rail_z" valueReference="10004" description="Rail displacement under wheel 1 (positive downward)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="wheel[2].x" valueReference="10010" description="Longitudinal position of wheel 2 on the track" causality="input" variability="continuous" unit="m" start="19.5"/>
    <Float64 name="wheel[2].z" valueReference="10011" description="Vertical displacement of wheel 2 (positive downward)" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="wheel[2].vz" valueReference="10012" description="Vertical velocity of wheel 2 (extrapolates z inside a step)" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="wheel[2].F" valueReference="10013" description="Wheel-rail contact force of wheel 2 (positive in compression)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="wheel[2].rail_z" valueReference="10014" description="Rail displacement under wheel 2 (positive downward)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="wheel[3].x" valueReference="10020" description="Longitudinal position of wheel 3 on the track" causality="input" variability="continuous" unit="m" start="4.625"/>
    <Float64 name="wheel[3].z" valueReference="10021" description="Vertical displacement of wheel 3 (positive downward)" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="wheel[3].vz" valueReference="10022" description="Vertical velocity of wheel 3 (extrapolates z inside a step)" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="wheel[3].F" valueReference="10023" description="Wheel-rail contact force of wheel 3 (positive in compression)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="wheel[3].rail_z" valueReference="10024" description="Rail displacement under wheel 3 (positive downward)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="wheel[4].x" valueReference="10030" description="Longitudinal position of wheel 4 on the track" causality="input" variability="continuous" unit="m" start="2.125"/>
    <Float64 name="wheel[4].z" valueReference="10031" description="Vertical displacement of wheel 4 (positive downward)" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="wheel[4].vz" valueReference="10032" description="Vertical velocity of wheel 4 (extrapolates z inside a step)" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="wheel[4].F" valueReference="10033" description="Wheel-rail contact force of wheel 4 (positive in compression)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="wheel[4].rail_z" valueReference="10034" description="Rail displacement under wheel 4 (positive downward)" causality="output" variability="continuous" initial="calculated" unit="m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="10003" dependencies="10000 10001"/>
    <Output valueReference="10004" dependencies="10000"/>
    <Output valueReference="10013" dependencies="10010 10011"/>
    <Output valueReference="10014" dependencies="10010"/>
    <Output valueReference="10023" dependencies="10020 10021"/>
    <Output valueReference="10024" dependencies="10020"/>
    <Output valueReference="10033" dependencies="10030 10031"/>
    <Output valueReference="10034" dependencies="10030"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="10003"/>
    <InitialUnknown valueReference="10004"/>
    <InitialUnknown valueReference="10013"/>
    <InitialUnknown valueReference="10014"/>
    <InitialUnknown valueReference="10023"/>
    <InitialUnknown valueReference="10024"/>
    <InitialUnknown valueReference="10033"/>
    <InitialUnknown valueReference="10034"/>
  </ModelStructure>
</fmiModelDescription>
