<?xml version="1.0" encoding="UTF-8"?>
<!-- Hand-written and authoritative: fmu-plant/build.rs generates the value-reference table from this file. -->
<!-- Keep ModelVariables in this order: inputs, outputs, parameters. New parameters are appended at the end, -->
<!-- so the 1-based indices in ModelStructure never shift. The build fails if ModelStructure is not truthful. -->
<!-- Change the guid whenever a variable, a value reference or a unit changes. -->
<fmiModelDescription fmiVersion="2.0" modelName="agv_plant" guid="{8c3f5a52-6f1e-4d0b-9a57-3c2e4b7d9e10}"
  description="Fourteen-DoF HMMWV-class truck with Magic Formula tires, diesel powertrain and hydraulic brake (thesis Ch. 2.2)"
  version="0.1.0" generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="agv_plant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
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
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-05"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: illegal call sequences, invalid arguments, failed model evaluations (always reported)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logCalls" description="Trace of every FMI function call"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="steering_angle" valueReference="1" causality="input" variability="continuous" description="Road-wheel steering angle of both front wheels (positive to the left)">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="throttle" valueReference="2" causality="input" variability="continuous" description="Throttle pedal position, 0 released to 1 fully pressed (powertrain mode)">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="brake" valueReference="3" causality="input" variability="continuous" description="Brake pedal position, 0 released to 1 fully pressed (powertrain mode)">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="drive_torque" valueReference="4" causality="input" variability="continuous" description="Total wheel torque command, split evenly to the four wheels (torque mode, use_powertrain = false); negative brakes">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="x" valueReference="1000" causality="output" variability="continuous" initial="calculated" description="Inertial x position of the vehicle front centre (point of eqs 2.31-2.32)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="y" valueReference="1001" causality="output" variability="continuous" initial="calculated" description="Inertial y position of the vehicle front centre (point of eqs 2.31-2.32)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="X" valueReference="1002" causality="output" variability="continuous" initial="calculated" description="Inertial X position of the sprung-mass centre of gravity">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="Y" valueReference="1003" causality="output" variability="continuous" initial="calculated" description="Inertial Y position of the sprung-mass centre of gravity">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="Z" valueReference="1004" causality="output" variability="continuous" initial="calculated" description="Inertial Z position (height) of the sprung-mass centre of gravity">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="psi" valueReference="1005" causality="output" variability="continuous" initial="calculated" description="Yaw angle (Cardan)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="phi" valueReference="1006" causality="output" variability="continuous" initial="calculated" description="Roll angle (Cardan)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="theta" valueReference="1007" causality="output" variability="continuous" initial="calculated" description="Pitch angle (Cardan)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="U" valueReference="1008" causality="output" variability="continuous" initial="calculated" description="Longitudinal velocity of the sprung mass in the body frame">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="V" valueReference="1009" causality="output" variability="continuous" initial="calculated" description="Lateral velocity of the sprung mass in the body frame">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="W" valueReference="1010" causality="output" variability="continuous" initial="calculated" description="Vertical velocity of the sprung mass in the body frame">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="yaw_rate" valueReference="1011" causality="output" variability="continuous" initial="calculated" description="Yaw angular velocity omega_z">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="roll_rate" valueReference="1012" causality="output" variability="continuous" initial="calculated" description="Roll angular velocity omega_x">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="pitch_rate" valueReference="1013" causality="output" variability="continuous" initial="calculated" description="Pitch angular velocity omega_y">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="a_x" valueReference="1014" causality="output" variability="continuous" initial="calculated" description="Longitudinal acceleration of the centre of gravity in the body frame">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="a_y" valueReference="1015" causality="output" variability="continuous" initial="calculated" description="Lateral acceleration of the centre of gravity in the body frame">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="Fz_fl" valueReference="1016" causality="output" variability="continuous" initial="calculated" description="Vertical tire load, front left">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="Fz_fr" valueReference="1017" causality="output" variability="continuous" initial="calculated" description="Vertical tire load, front right">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="Fz_rl" valueReference="1018" causality="output" variability="continuous" initial="calculated" description="Vertical tire load, rear left">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="Fz_rr" valueReference="1019" causality="output" variability="continuous" initial="calculated" description="Vertical tire load, rear right">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="Fx_fl" valueReference="1020" causality="output" variability="continuous" initial="calculated" description="Longitudinal tire force, front left">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="Fx_fr" valueReference="1021" causality="output" variability="continuous" initial="calculated" description="Longitudinal tire force, front right">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="Fx_rl" valueReference="1022" causality="output" variability="continuous" initial="calculated" description="Longitudinal tire force, rear left">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="Fx_rr" valueReference="1023" causality="output" variability="continuous" initial="calculated" description="Longitudinal tire force, rear right">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="Fy_fl" valueReference="1024" causality="output" variability="continuous" initial="calculated" description="Lateral tire force, front left">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="Fy_fr" valueReference="1025" causality="output" variability="continuous" initial="calculated" description="Lateral tire force, front right">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="Fy_rl" valueReference="1026" causality="output" variability="continuous" initial="calculated" description="Lateral tire force, rear left">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="Fy_rr" valueReference="1027" causality="output" variability="continuous" initial="calculated" description="Lateral tire force, rear right">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="alpha_fl" valueReference="1028" causality="output" variability="continuous" initial="calculated" description="Tire slip angle, front left">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="alpha_fr" valueReference="1029" causality="output" variability="continuous" initial="calculated" description="Tire slip angle, front right">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="alpha_rl" valueReference="1030" causality="output" variability="continuous" initial="calculated" description="Tire slip angle, rear left">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="alpha_rr" valueReference="1031" causality="output" variability="continuous" initial="calculated" description="Tire slip angle, rear right">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="kappa_fl" valueReference="1032" causality="output" variability="continuous" initial="calculated" description="Tire longitudinal slip ratio, front left">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="kappa_fr" valueReference="1033" causality="output" variability="continuous" initial="calculated" description="Tire longitudinal slip ratio, front right">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="kappa_rl" valueReference="1034" causality="output" variability="continuous" initial="calculated" description="Tire longitudinal slip ratio, rear left">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="kappa_rr" valueReference="1035" causality="output" variability="continuous" initial="calculated" description="Tire longitudinal slip ratio, rear right">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="omega_fl" valueReference="1036" causality="output" variability="continuous" initial="calculated" description="Wheel spin angular velocity, front left">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="omega_fr" valueReference="1037" causality="output" variability="continuous" initial="calculated" description="Wheel spin angular velocity, front right">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="omega_rl" valueReference="1038" causality="output" variability="continuous" initial="calculated" description="Wheel spin angular velocity, rear left">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="omega_rr" valueReference="1039" causality="output" variability="continuous" initial="calculated" description="Wheel spin angular velocity, rear right">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="engine_speed" valueReference="1040" causality="output" variability="continuous" initial="calculated" description="Engine (flywheel, torque-converter pump) angular velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="brake_pressure" valueReference="1041" causality="output" variability="continuous" initial="calculated" description="Wheel-cylinder brake pressure P_w">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="gear" valueReference="1042" causality="output" variability="discrete" initial="calculated" description="Engaged gear of the automatic transmission (1 to 4)">
      <Integer/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="use_powertrain" valueReference="10" causality="parameter" variability="fixed" description="Longitudinal mode: true = throttle and brake through powertrain and hydraulic brake (Ch. 6-7); false = drive_torque applied directly (Ch. 3, 5)">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="initial_speed" valueReference="11" causality="parameter" variability="fixed" description="Initial longitudinal speed U at the start time">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="initial_x" valueReference="12" causality="parameter" variability="fixed" description="Initial inertial X position of the centre of gravity">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="initial_y" valueReference="13" causality="parameter" variability="fixed" description="Initial inertial Y position of the centre of gravity">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="initial_yaw" valueReference="14" causality="parameter" variability="fixed" description="Initial yaw angle psi">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="M_s" valueReference="100" causality="parameter" variability="fixed" description="Sprung mass (Table 7.1)">
      <Real unit="kg" min="0" start="2272.0"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="M_u" valueReference="101" causality="parameter" variability="fixed" description="Total unsprung mass of the four corners (Table 7.1)">
      <Real unit="kg" min="0" start="417.0"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="I_zz" valueReference="102" causality="parameter" variability="fixed" description="Yaw moment of inertia of the sprung mass (Table 7.1)">
      <Real unit="kg.m2" min="0" start="4600.0"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="L_f" valueReference="103" causality="parameter" variability="fixed" description="Distance from the centre of gravity to the front axle; L_r = L_v - L_f (Table 7.1)">
      <Real unit="m" min="0" start="1.7"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="h_CG" valueReference="104" causality="parameter" variability="fixed" description="Height of the centre of gravity above ground (Table 7.1)">
      <Real unit="m" min="0" start="0.99"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="pCy1" valueReference="105" causality="parameter" variability="fixed" description="Magic Formula lateral shape factor C_y (Table 7.1)">
      <Real unit="1" start="1.3"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="pDy1" valueReference="106" causality="parameter" variability="fixed" description="Magic Formula lateral friction mu_y at nominal load (Table 7.1)">
      <Real unit="1" start="0.9"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="pDy2" valueReference="107" causality="parameter" variability="fixed" description="Magic Formula variation of lateral friction with load (Table 7.1)">
      <Real unit="1" start="-0.1"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="pEy1" valueReference="108" causality="parameter" variability="fixed" description="Magic Formula lateral curvature E_y at nominal load (Table 7.1)">
      <Real unit="1" start="-0.7"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="pEy2" valueReference="109" causality="parameter" variability="fixed" description="Magic Formula variation of lateral curvature with load (Table 7.1)">
      <Real unit="1" start="0.1"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="pKy1" valueReference="110" causality="parameter" variability="fixed" description="Magic Formula maximum of cornering stiffness K_y / F_z0 (Table 7.1)">
      <Real unit="1" start="-12.0"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="pKy2" valueReference="111" causality="parameter" variability="fixed" description="Magic Formula load at which K_y reaches its maximum, in units of F_z0 (Table 7.1)">
      <Real unit="1" start="2.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
