<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SlabTrack" guid="{fcd19afd-9e39-96bf-029c-e0062e994b0e}" description="CRTS I slab track on a Kelvin subgrade with an uneven settlement (contact / gapped / partial), exchanging wheel kinematics for wheel-rail forces" version="0.1.0" generationTool="slabtrack-fmi 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SlabTrack" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <DefaultExperiment startTime="0.0" stopTime="0.1" stepSize="0.0001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="zone.contact_ratio" valueReference="1" description="Share of the settlement length where the base bears on the subgrade" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="zone.support_force" valueReference="2" description="Subgrade reaction inside the settlement zone" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="zone.max_gap" valueReference="3" description="Largest gap between base and settled subgrade" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe.rail.z" valueReference="4" description="Rail displacement at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe.rail.v" valueReference="5" description="Rail velocity at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.rail.a" valueReference="6" description="Rail acceleration at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="probe.slab.z" valueReference="7" description="Slab displacement at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe.slab.v" valueReference="8" description="Slab velocity at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.slab.a" valueReference="9" description="Slab acceleration at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="probe.base.z" valueReference="10" description="Concrete base displacement at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="probe.base.v" valueReference="11" description="Concrete base velocity at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="probe.base.a" valueReference="12" description="Concrete base acceleration at run.probe_x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="solver.iterations" valueReference="13" description="Contact iterations used in the last communication step (most of any internal step)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="settlement.pattern" valueReference="99" description="Support pattern in the settlement zone: contact / gapped / partial (default partial)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Pattern" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle.speed" valueReference="100" description="Train speed (default 300 km/h; paper validates at 292 km/h)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="83.33333333333333" min="0.0" max="150.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact.kh" valueReference="103" description="Linear Hertz stiffness K_H (default 1.2e9 N/m; Zhai)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="1200000000.0" min="1000000.0" max="100000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.EI" valueReference="104" description="Rail bending stiffness, CHN60 (default 6.625e6 N·m²; Zhai et al. 2004)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N·m²" start="6625000.0" min="100000.0" max="100000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="rail.m" valueReference="105" description="Rail mass per length, CHN60 (default 60.64 kg/m; Zhai et al. 2004)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" start="60.64" min="1.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.k" valueReference="106" description="Fastener stiffness K_rs (default 4.0e7 N/m; SV 2020)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="40000000.0" min="100000.0" max="10000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.c" valueReference="107" description="Fastener damping C_rs (default 5.2e4 N·s/m; SV 2020)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N·s/m" start="52000.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="fastener.spacing" valueReference="108" description="Fastener spacing (default 0.629 m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.629" min="0.1" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.wavelength" valueReference="109" description="Settlement wavelength L (default 5 m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5.0" min="0.5" max="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.depth" valueReference="110" description="Settlement depth H, the maximum of the trough (default 15 mm)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.015" min="0.0" max="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="settlement.start" valueReference="111" description="Start x_0 of the trough (default 57.5 m: centred at 60 m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="57.5" min="0.0" max="120.0"/>
    </ScalarVariable>
    <ScalarVariable name="numerics.dt" valueReference="112" description="Newmark time step (default 1e-4 s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0001" min="1e-6" max="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="run.probe_x" valueReference="113" description="Position of the probes (default 60 m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="60.0" min="0.0" max="120.768"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].x" valueReference="10000" description="Longitudinal position of wheel 1 on the track" causality="input" variability="continuous">
      <Real unit="m" start="22.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].z" valueReference="10001" description="Vertical displacement of wheel 1 (positive downward)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].vz" valueReference="10002" description="Vertical velocity of wheel 1 (extrapolates z inside a step)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].F" valueReference="10003" description="Wheel-rail contact force of wheel 1 (positive in compression)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].rail_z" valueReference="10004" description="Rail displacement under wheel 1 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].x" valueReference="10010" description="Longitudinal position of wheel 2 on the track" causality="input" variability="continuous">
      <Real unit="m" start="19.5"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].z" valueReference="10011" description="Vertical displacement of wheel 2 (positive downward)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].vz" valueReference="10012" description="Vertical velocity of wheel 2 (extrapolates z inside a step)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].F" valueReference="10013" description="Wheel-rail contact force of wheel 2 (positive in compression)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].rail_z" valueReference="10014" description="Rail displacement under wheel 2 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].x" valueReference="10020" description="Longitudinal position of wheel 3 on the track" causality="input" variability="continuous">
      <Real unit="m" start="4.625"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].z" valueReference="10021" description="Vertical displacement of wheel 3 (positive downward)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].vz" valueReference="10022" description="Vertical velocity of wheel 3 (extrapolates z inside a step)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].F" valueReference="10023" description="Wheel-rail contact force of wheel 3 (positive in compression)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].rail_z" valueReference="10024" description="Rail displacement under wheel 3 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].x" valueReference="10030" description="Longitudinal position of wheel 4 on the track" causality="input" variability="continuous">
      <Real unit="m" start="2.125"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].z" valueReference="10031" description="Vertical displacement of wheel 4 (positive downward)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].vz" valueReference="10032" description="Vertical velocity of wheel 4 (extrapolates z inside a step)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].F" valueReference="10033" description="Wheel-rail contact force of wheel 4 (positive in compression)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].rail_z" valueReference="10034" description="Rail displacement under wheel 4 (positive downward)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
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
      <Unknown index="31" dependencies="28 29"/>
      <Unknown index="32" dependencies="28"/>
      <Unknown index="36" dependencies="33 34"/>
      <Unknown index="37" dependencies="33"/>
      <Unknown index="41" dependencies="38 39"/>
      <Unknown index="42" dependencies="38"/>
      <Unknown index="46" dependencies="43 44"/>
      <Unknown index="47" dependencies="43"/>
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
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
