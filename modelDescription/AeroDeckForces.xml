<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AeroDeckForces" guid="{974c8968-99b2-0ef1-6620-dd9821f6b60e}" description="Aerodynamic force element of a bridge-deck section: nonlinear corrected quasi-steady forces with slow-angle and rheological-model states; wind and motion in, forces out" version="0.1.0" license="MIT OR Apache-2.0" generationTool="aerodeck 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AeroDeckForces" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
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
    <ScalarVariable name="y" valueReference="3" description="Horizontal displacement y of the section" causality="input" variability="continuous">
      <Real unit="m" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="4" description="Vertical displacement z, up positive" causality="input" variability="continuous">
      <Real unit="m" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="5" description="Rotation theta, nose up positive" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ydot" valueReference="6" description="Horizontal velocity" causality="input" variability="continuous">
      <Real unit="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="zdot" valueReference="7" description="Vertical velocity" causality="input" variability="continuous">
      <Real unit="m/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="thetadot" valueReference="8" description="Angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" min="-1000.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ydd" valueReference="9" description="Horizontal acceleration (only for the RM added-mass term of the forces; default 0)" causality="input" variability="continuous">
      <Real unit="m/s2" min="-100000.0" max="100000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="zdd" valueReference="10" description="Vertical acceleration (only for the RM added-mass term of the forces; default 0)" causality="input" variability="continuous">
      <Real unit="m/s2" min="-100000.0" max="100000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="thetadd" valueReference="11" description="Angular acceleration (only for the RM added-mass term of the forces; default 0)" causality="input" variability="continuous">
      <Real unit="rad/s2" displayUnit="deg/s2" min="-100000.0" max="100000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="Fy" valueReference="12" description="Aerodynamic drag force F_y on the section length L (QSTC + RM)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="Fz" valueReference="13" description="Aerodynamic lift force F_z on the section length L (QSTC + RM)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="Ftheta" valueReference="14" description="Aerodynamic moment F_theta on the section length L (QSTC + RM)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="15" description="Kinematic angle of attack alpha = theta + atan2(w - zdot, V + u - ydot)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="slow_angle" valueReference="16" description="Slow angle of attack alpha_s (low-pass filtered alpha, cut-off V/(B V*_LF))" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="status" valueReference="17" description="0 ok, 1 the response diverged (fmi2DoStep returned fmi2Discard)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="B" valueReference="18" description="Deck chord B [section.chord]" causality="parameter" variability="fixed">
      <Real unit="m" min="0.01" max="1000.0" start="1.17"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="19" description="Section length L over which forces and masses are integrated [section.length]" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="10000.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="air_density" valueReference="20" description="Air density rho [section.air_density]" causality="parameter" variability="fixed">
      <Real unit="kg/m3" min="0.1" max="10.0" start="1.225"/>
    </ScalarVariable>
    <ScalarVariable name="rm_self_excited" valueReference="21" description="Include the RM correction of the self-excited forces [aero.rm.self_excited]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="rm_buffeting" valueReference="22" description="Include the buffeting RMs (aerodynamic admittance) [aero.rm.buffeting]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="rm_schedule_on_slow_angle" valueReference="23" description="Schedule B1 and the RM parameters on the slow angle (false: frozen at the static angle) [aero.rm.schedule_on_slow_angle]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="static_linearized" valueReference="24" description="Static coefficients linearised at the static angle [aero.static.linearized]" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="qstc_b1_correction" valueReference="25" description="Include the B1 rate terms of the QSTC [aero.qstc.b1_correction]" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="slow_angle_vstar" valueReference="26" description="Reduced-velocity threshold V*_LF of the slow-angle filter [aero.rm.slow_angle_vstar]" causality="parameter" variability="fixed">
      <Real min="0.001" max="1000.0" start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="divergence_angle" valueReference="27" description="|theta| above which the run is declared diverging [run.divergence_angle]" causality="parameter" variability="tunable">
      <Real unit="rad" displayUnit="deg" min="1e-6" max="3.141592653589793" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="internal_step" valueReference="28" description="Largest internal RK4 step: each communication step H is split into ceil(H/internal_step) equal RK4 steps with the inputs held (at most 1e5 per fmi2DoStep, else fmi2Error)" causality="parameter" variability="tunable">
      <Real unit="s" min="1e-6" max="0.1" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="config_file" valueReference="29" description="Configuration TOML: a relative path is resolved inside the FMU resources folder and may not leave it; an absolute path is read as given on the importer&apos;s file system. Regular files up to 16 MiB only. Parameters not set explicitly take its values" causality="parameter" variability="fixed">
      <String start="bb3t-c1-test1-3.toml"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 11 12"/>
      <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 11 12"/>
      <Unknown index="15" dependencies="1 2 3 4 5 6 7 8 9 10 11 12"/>
      <Unknown index="16" dependencies="1 2 3 4 5 6 7 8 9 10 11 12"/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
