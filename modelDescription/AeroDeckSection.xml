<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AeroDeckSection" guid="{8b49afdd-ee54-7164-ed6e-5cc7a341bb51}" description="Bridge-deck section in the wind: 3-DOF structure with nonlinear corrected quasi-steady forces and rheological-model states; wind in, motion and forces out" version="0.1.0" license="MIT OR Apache-2.0" generationTool="aerodeck 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AeroDeckSection" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="kg.m2/m">
      <BaseUnit kg="1" m="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded steps (the response diverged)"/>
    <Category name="logStatusError" description="Errors: illegal calls, invalid arguments, failed model set-up"/>
    <Category name="logAll" description="Debug messages of every call that changes the instance"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="V" valueReference="0" description="Mean wind speed V (the static equilibrium and frozen-schedule angle use its value at initialisation)" causality="input" variability="continuous">
      <Real unit="m/s" min="0.0" max="200.0" start="13.3"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" description="Along-wind fluctuation u" causality="input" variability="continuous">
      <Real unit="m/s" min="-200.0" max="200.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="2" description="Vertical wind fluctuation w, up positive" causality="input" variability="continuous">
      <Real unit="m/s" min="-200.0" max="200.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="3" description="Horizontal (along-wind) displacement y" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="4" description="Vertical displacement z, up positive" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="5" description="Rotation theta, nose up positive" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="ydot" valueReference="6" description="Horizontal velocity" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="zdot" valueReference="7" description="Vertical velocity" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="thetadot" valueReference="8" description="Angular velocity" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="Fy" valueReference="9" description="Aerodynamic drag force F_y on the section length L (QSTC + RM)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="Fz" valueReference="10" description="Aerodynamic lift force F_z on the section length L (QSTC + RM)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="Ftheta" valueReference="11" description="Aerodynamic moment F_theta on the section length L (QSTC + RM)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="12" description="Kinematic angle of attack alpha = theta + atan2(w - zdot, V + u - ydot)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="slow_angle" valueReference="13" description="Slow angle of attack alpha_s (low-pass filtered alpha, cut-off V/(B V*_LF))" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="status" valueReference="14" description="0 ok, 1 the response diverged (fmi2DoStep returned fmi2Discard)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="B" valueReference="15" description="Deck chord B [section.chord]" causality="parameter" variability="fixed">
      <Real unit="m" min="0.01" max="1000.0" start="1.17"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="16" description="Section length L over which forces and masses are integrated [section.length]" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="10000.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="air_density" valueReference="17" description="Air density rho [section.air_density]" causality="parameter" variability="fixed">
      <Real unit="kg/m3" min="0.1" max="10.0" start="1.225"/>
    </ScalarVariable>
    <ScalarVariable name="mass" valueReference="18" description="Mass per unit length m for y and z [structure.mass]" causality="parameter" variability="fixed">
      <Real unit="kg/m" min="0.001" max="10000000.0" start="17.42"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="19" description="Mass moment of inertia per unit length I_theta [structure.inertia]" causality="parameter" variability="fixed">
      <Real unit="kg.m2/m" min="1e-6" max="10000000000.0" start="2.59"/>
    </ScalarVariable>
    <ScalarVariable name="f_y" valueReference="20" description="Natural frequency of y at V = 0 (&gt; 0 unless restrained) [structure.frequency.y]" causality="parameter" variability="fixed">
      <Real unit="Hz" min="0.0" max="100.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="f_z" valueReference="21" description="Natural frequency of z at V = 0 (&gt; 0 unless restrained) [structure.frequency.z]" causality="parameter" variability="fixed">
      <Real unit="Hz" min="0.0" max="100.0" start="1.92"/>
    </ScalarVariable>
    <ScalarVariable name="f_theta" valueReference="22" description="Natural frequency of theta at V = 0 (&gt; 0 unless restrained) [structure.frequency.theta]" causality="parameter" variability="fixed">
      <Real unit="Hz" min="0.0" max="100.0" start="2.38"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_y" valueReference="23" description="Structural damping ratio of y (ratio, 0.0037 = 0.37 %) [structure.damping_ratio.y]" causality="parameter" variability="fixed">
      <Real min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_z" valueReference="24" description="Structural damping ratio of z [structure.damping_ratio.z]" causality="parameter" variability="fixed">
      <Real min="0.0" max="1.0" start="0.0037"/>
    </ScalarVariable>
    <ScalarVariable name="zeta_theta" valueReference="25" description="Structural damping ratio of theta [structure.damping_ratio.theta]" causality="parameter" variability="fixed">
      <Real min="0.0" max="1.0" start="0.0038"/>
    </ScalarVariable>
    <ScalarVariable name="restrained_y" valueReference="26" description="Hold y at zero [structure.restrained.y]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="restrained_z" valueReference="27" description="Hold z at zero [structure.restrained.z]" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="restrained_theta" valueReference="28" description="Hold theta at zero [structure.restrained.theta]" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="rm_self_excited" valueReference="29" description="Include the RM correction of the self-excited forces [aero.rm.self_excited]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="rm_buffeting" valueReference="30" description="Include the buffeting RMs (aerodynamic admittance) [aero.rm.buffeting]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="rm_schedule_on_slow_angle" valueReference="31" description="Schedule B1 and the RM parameters on the slow angle (false: frozen at the static angle) [aero.rm.schedule_on_slow_angle]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="static_linearized" valueReference="32" description="Static coefficients linearised at the static angle [aero.static.linearized]" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="qstc_b1_correction" valueReference="33" description="Include the B1 rate terms of the QSTC [aero.qstc.b1_correction]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="slow_angle_vstar" valueReference="34" description="Reduced-velocity threshold V*_LF of the slow-angle filter [aero.rm.slow_angle_vstar]" causality="parameter" variability="fixed">
      <Real min="0.001" max="1000.0" start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="start_at_equilibrium" valueReference="35" description="Start from the static equilibrium at the initial V [run.start_at_equilibrium]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="divergence_angle" valueReference="36" description="|theta| above which the run is declared diverging [run.divergence_angle]" causality="parameter" variability="tunable">
      <Real unit="rad" displayUnit="deg" min="1e-6" max="3.141592653589793" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="internal_step" valueReference="37" description="Largest internal RK4 step: each communication step H is split into ceil(H/internal_step) equal RK4 steps with the inputs held (at most 1e5 per fmi2DoStep, else fmi2Error)" causality="parameter" variability="tunable">
      <Real unit="s" min="1e-6" max="0.1" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="config_file" valueReference="38" description="Configuration TOML: a relative path is resolved inside the FMU resources folder and may not leave it; an absolute path is read as given on the importer&apos;s file system. Regular files up to 16 MiB only. Parameters not set explicitly take its values" causality="parameter" variability="fixed">
      <String start="bb3t-c1-test1-3.toml"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies="1 2 3"/>
      <Unknown index="11" dependencies="1 2 3"/>
      <Unknown index="12" dependencies="1 2 3"/>
      <Unknown index="13" dependencies="1 2 3"/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
