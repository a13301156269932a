<?xml version="1.0" encoding="UTF-8"?>
<!-- Hand-written and authoritative: fmu-plant/build.rs generates the value-reference table from this file. -->
<!-- Keep ModelVariables in this order: inputs, outputs, parameters. New parameters are appended at the end, -->
<!-- so the 1-based indices in ModelStructure never shift. The build fails if ModelStructure is not truthful. -->
<!-- Change the guid whenever a variable, a value reference or a unit changes. -->
<fmiModelDescription fmiVersion="2.0" modelName="agv_plant" guid="{73cb14f0-5bfd-4f02-81ac-cfdced1b9c11}"
  description="Fourteen-DoF HMMWV-class truck with Magic Formula tires, diesel powertrain and hydraulic brake (thesis Ch. 2.2)"
  version="0.1.0" generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="16">
  <ModelExchange modelIdentifier="agv_plant" needsExecutionTool="false" completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="Pa/m3">
      <BaseUnit kg="1" m="-4" s="-2"/>
    </Unit>
    <Unit name="Pa/m6">
      <BaseUnit kg="1" m="-7" s="-2"/>
    </Unit>
    <Unit name="Pa/m9">
      <BaseUnit kg="1" m="-10" s="-2"/>
    </Unit>
    <Unit name="N.m/Pa">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit rad="1" s="-2"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="m3/s">
      <BaseUnit m="3" s="-1"/>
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
    <ScalarVariable name="M_s" valueReference="100" causality="parameter" variability="fixed" description="Sprung mass [kg]. T7.1 (2251.5 kg).">
      <Real unit="kg" start="2251.5"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="M_u" valueReference="101" causality="parameter" variability="fixed" description="Unsprung mass per corner [kg]. T7.1 (109.3 kg; 4 M_u + M_s = 2689 kg, T6.1).">
      <Real unit="kg" start="109.3"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="I_zz" valueReference="102" causality="parameter" variability="fixed" description="Yaw inertia [kg m^2]. T7.1 (4110.1). Used as the whole-vehicle yaw inertia, as the bicycle models of the MPC use it: the unsprung masses follow the body horizontally.">
      <Real unit="kg.m2" start="4110.1"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="I_xx" valueReference="200" causality="parameter" variability="fixed" description="Roll inertia of the sprung mass [kg m^2]. UWS 1289 kg m^2 for a 2098 kg sprung mass, scaled by mass to 2251.5 kg.">
      <Real unit="kg.m2" start="1383.3095805529076"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="I_yy" valueReference="201" causality="parameter" variability="fixed" description="Pitch inertia of the sprung mass [kg m^2]. UWS 3718 kg m^2 for 2098 kg, scaled by mass.">
      <Real unit="kg.m2" start="3990.027168732126"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="L_f" valueReference="103" causality="parameter" variability="fixed" description="CoG to front axle [m]. T7.1 (1.58 m).">
      <Real unit="m" start="1.58"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="L_v" valueReference="202" causality="parameter" variability="fixed" description="Wheelbase L_v = L_f + L_r [m]. T6.1 (3.30 m); L_r = L_v - L_f.">
      <Real unit="m" start="3.3"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="L_t" valueReference="203" causality="parameter" variability="fixed" description="Track width [m]. CAL: the steady-state lateral load transfer of any rigid-roll vehicle sums to M_t h_CG / L_t per unit a_y, so K_zyf + K_zyr = 675 + 1076 N/(m/s^2) (Fig. 6.4) with M_t = 2689 kg and h_CG = 0.99 m (the same pair that gives K_zx = M_t h_CG / L_v = 806, Fig. 6.3) gives L_t = 1.52 m. (The real HMMWV: 1.82 m.)">
      <Real unit="m" start="1.52"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="h_CG" valueReference="104" causality="parameter" variability="fixed" description="Height of the whole-vehicle CoG above the ground at rest [m]. T7.1 (0.99 m).">
      <Real unit="m" start="0.99"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="h_rc_f" valueReference="204" causality="parameter" variability="fixed" description="Front roll-centre height [m]. UWS (0.379 m).">
      <Real unit="m" start="0.379"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="h_rc_r" valueReference="205" causality="parameter" variability="fixed" description="Rear roll-centre height [m]. UWS (0.327 m).">
      <Real unit="m" start="0.327"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="k_susp_f" valueReference="206" causality="parameter" variability="fixed" description="Front suspension spring stiffness per corner [N/m]. CAL: with springs as the only roll stiffness (no stabiliser bar, Sec. 2.2), the share of the elastic roll moment on the front axle is k_f/(k_f + k_r); 0.284 reproduces K_zyf/K_zyr = 675/1076 (Fig. 6.4) with the UWS roll centres. Rear stiffness from UWS (about 150 kN/m).">
      <Real unit="N/m" start="59500.0"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="k_susp_r" valueReference="207" causality="parameter" variability="fixed" description="Rear suspension spring stiffness per corner [N/m]. UWS (about 150 kN/m).">
      <Real unit="N/m" start="150000.0"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="b_susp_f" valueReference="208" causality="parameter" variability="fixed" description="Front suspension damping per corner [N s/m]. Damping ratio 0.4 of the front corner sprung mode: 2 * 0.4 * sqrt(k_f * M_s L_r / (2 L_v)).">
      <Real unit="N.s/m" start="4726.903118417924"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="b_susp_r" valueReference="209" causality="parameter" variability="fixed" description="Rear suspension damping per corner [N s/m]. Damping ratio 0.4 of the rear corner mode.">
      <Real unit="N.s/m" start="7193.299912860833"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="k_tire" valueReference="210" causality="parameter" variability="fixed" description="Tire vertical stiffness [N/m]. CHR (411-442 kN/m).">
      <Real unit="N/m" start="420000.0"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="b_tire" valueReference="211" causality="parameter" variability="fixed" description="Tire vertical damping [N s/m]. Small structural damping of a truck tire (about 1 % critical of the wheel hop mode); the thesis&#x27;s model has none stated.">
      <Real unit="N.s/m" start="250.0"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="R_t" valueReference="212" causality="parameter" variability="fixed" description="Tire radius, used as rolling and loaded radius [m]. T6.1 (0.55 m; TIR unloaded 0.548 m).">
      <Real unit="m" start="0.55"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="I_w" valueReference="213" causality="parameter" variability="fixed" description="Wheel spin inertia per wheel [kg m^2]. CHR wheel 0.62 + tire 6.69 kg m^2.">
      <Real unit="kg.m2" start="7.3100000000000005"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="FNOMIN" valueReference="214" causality="parameter" variability="fixed" description="Nominal load FNOMIN [N]. TIR (35 000 N).">
      <Real unit="N" start="35000.0"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="LFZO" valueReference="215" causality="parameter" variability="fixed" description="Nominal load scaling LFZO [-]. TIR (0.5809: effective nominal load 20 330 N).">
      <Real unit="1" start="0.5809"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="pCy1" valueReference="105" causality="parameter" variability="fixed" description="Lateral shape factor [-]. T7.1 / TIR.">
      <Real unit="1" start="1.5874"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="pDy1" valueReference="106" causality="parameter" variability="fixed" description="Lateral friction at nominal load [-]. T7.1 / TIR.">
      <Real unit="1" start="0.73957"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="pDy2" valueReference="107" causality="parameter" variability="fixed" description="Variation of lateral friction with load [-]. T7.1 / TIR.">
      <Real unit="1" start="-0.075004"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="pEy1" valueReference="108" causality="parameter" variability="fixed" description="Lateral curvature at nominal load [-]. T7.1 / TIR.">
      <Real unit="1" start="0.37562"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="pEy2" valueReference="109" causality="parameter" variability="fixed" description="Variation of lateral curvature with load [-]. T7.1 / TIR.">
      <Real unit="1" start="-0.069325"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="pKy1" valueReference="110" causality="parameter" variability="fixed" description="Maximum cornering stiffness / nominal load [-]. T7.1 / TIR.">
      <Real unit="1" start="-10.289"/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="pKy2" valueReference="111" causality="parameter" variability="fixed" description="Load at which the cornering stiffness peaks / nominal load [-]. T7.1 / TIR.">
      <Real unit="1" start="3.3343"/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="pHy1" valueReference="216" causality="parameter" variability="fixed" description="Horizontal shift of the lateral curve [-]. TIR has 0.0056509; 0 here because the thesis&#x27;s model and its bicycle-model derivations assume a symmetric tire, and a left and a right steer must mirror each other.">
      <Real unit="1" start="0.0"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="pVy1" valueReference="217" causality="parameter" variability="fixed" description="Vertical shift of the lateral curve / load [-]. TIR has 0.015216; 0 for symmetry (see pHy1).">
      <Real unit="1" start="0.0"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="pCx1" valueReference="218" causality="parameter" variability="fixed" description="Longitudinal shape factor [-]. TIR.">
      <Real unit="1" start="1.7204"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="pDx1" valueReference="219" causality="parameter" variability="fixed" description="Longitudinal friction at nominal load [-]. TIR.">
      <Real unit="1" start="0.77751"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="pDx2" valueReference="220" causality="parameter" variability="fixed" description="Variation of longitudinal friction with load [-]. TIR.">
      <Real unit="1" start="-0.24431"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="pEx1" valueReference="221" causality="parameter" variability="fixed" description="Longitudinal curvature at nominal load [-]. TIR.">
      <Real unit="1" start="0.46659"/>
    </ScalarVariable>
    <!-- 87 -->
    <ScalarVariable name="pEx2" valueReference="222" causality="parameter" variability="fixed" description="Variation of longitudinal curvature with load [-]. TIR.">
      <Real unit="1" start="0.393"/>
    </ScalarVariable>
    <!-- 88 -->
    <ScalarVariable name="pEx3" valueReference="223" causality="parameter" variability="fixed" description="Variation of longitudinal curvature with load squared [-]. TIR.">
      <Real unit="1" start="0.076024"/>
    </ScalarVariable>
    <!-- 89 -->
    <ScalarVariable name="pEx4" valueReference="224" causality="parameter" variability="fixed" description="Longitudinal curvature asymmetry (drive vs brake) [-]. TIR.">
      <Real unit="1" start="2.65e-6"/>
    </ScalarVariable>
    <!-- 90 -->
    <ScalarVariable name="pKx1" valueReference="225" causality="parameter" variability="fixed" description="Longitudinal slip stiffness / load [-]. TIR.">
      <Real unit="1" start="14.848"/>
    </ScalarVariable>
    <!-- 91 -->
    <ScalarVariable name="pKx2" valueReference="226" causality="parameter" variability="fixed" description="Variation of slip stiffness with load [-]. TIR.">
      <Real unit="1" start="-9.8161"/>
    </ScalarVariable>
    <!-- 92 -->
    <ScalarVariable name="pKx3" valueReference="227" causality="parameter" variability="fixed" description="Exponent of slip stiffness with load [-]. TIR.">
      <Real unit="1" start="0.15818"/>
    </ScalarVariable>
    <!-- 93 -->
    <ScalarVariable name="rBx1" valueReference="228" causality="parameter" variability="fixed" description="Combined slip, Fx: slope factor [-]. TIR.">
      <Real unit="1" start="11.13"/>
    </ScalarVariable>
    <!-- 94 -->
    <ScalarVariable name="rBx2" valueReference="229" causality="parameter" variability="fixed" description="Combined slip, Fx: variation of slope with kappa [-]. TIR.">
      <Real unit="1" start="-12.494"/>
    </ScalarVariable>
    <!-- 95 -->
    <ScalarVariable name="rCx1" valueReference="230" causality="parameter" variability="fixed" description="Combined slip, Fx: shape factor [-]. TIR.">
      <Real unit="1" start="0.97505"/>
    </ScalarVariable>
    <!-- 96 -->
    <ScalarVariable name="rEx1" valueReference="231" causality="parameter" variability="fixed" description="Combined slip, Fx: curvature [-]. TIR.">
      <Real unit="1" start="-0.37196"/>
    </ScalarVariable>
    <!-- 97 -->
    <ScalarVariable name="rEx2" valueReference="232" causality="parameter" variability="fixed" description="Combined slip, Fx: curvature with load [-]. TIR.">
      <Real unit="1" start="0.0017379"/>
    </ScalarVariable>
    <!-- 98 -->
    <ScalarVariable name="rBy1" valueReference="233" causality="parameter" variability="fixed" description="Combined slip, Fy: slope factor [-]. TIR.">
      <Real unit="1" start="13.271"/>
    </ScalarVariable>
    <!-- 99 -->
    <ScalarVariable name="rBy2" valueReference="234" causality="parameter" variability="fixed" description="Combined slip, Fy: variation of slope with alpha [-]. TIR.">
      <Real unit="1" start="5.2405"/>
    </ScalarVariable>
    <!-- 100 -->
    <ScalarVariable name="rBy3" valueReference="235" causality="parameter" variability="fixed" description="Combined slip, Fy: alpha shift of the slope [-]. TIR.">
      <Real unit="1" start="1.15e-5"/>
    </ScalarVariable>
    <!-- 101 -->
    <ScalarVariable name="rCy1" valueReference="236" causality="parameter" variability="fixed" description="Combined slip, Fy: shape factor [-]. TIR.">
      <Real unit="1" start="1.01"/>
    </ScalarVariable>
    <!-- 102 -->
    <ScalarVariable name="rEy1" valueReference="237" causality="parameter" variability="fixed" description="Combined slip, Fy: curvature [-]. TIR.">
      <Real unit="1" start="0.010513"/>
    </ScalarVariable>
    <!-- 103 -->
    <ScalarVariable name="rEy2" valueReference="238" causality="parameter" variability="fixed" description="Combined slip, Fy: curvature with load [-]. TIR.">
      <Real unit="1" start="5.98e-5"/>
    </ScalarVariable>
    <!-- 104 -->
    <ScalarVariable name="rHy1" valueReference="239" causality="parameter" variability="fixed" description="Combined slip, Fy: kappa shift [-]. TIR.">
      <Real unit="1" start="0.028005"/>
    </ScalarVariable>
    <!-- 105 -->
    <ScalarVariable name="rHy2" valueReference="240" causality="parameter" variability="fixed" description="Combined slip, Fy: kappa shift with load [-]. TIR.">
      <Real unit="1" start="-4.88e-5"/>
    </ScalarVariable>
    <!-- 106 -->
    <ScalarVariable name="sigma_kappa" valueReference="241" causality="parameter" variability="fixed" description="Longitudinal relaxation length [m]. Pacejka (Tire and Vehicle Dynamics, ch. 7): sigma_kappa = C_Fkappa / C_Fx, about 0.3 m for a truck tire at nominal load.">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- 107 -->
    <ScalarVariable name="sigma_alpha" valueReference="242" causality="parameter" variability="fixed" description="Lateral relaxation length [m]. Pacejka ch. 7: about one tire radius for a truck tire.">
      <Real unit="m" start="0.55"/>
    </ScalarVariable>
    <!-- 108 -->
    <ScalarVariable name="v_low" valueReference="243" causality="parameter" variability="fixed" description="Speed below which low-speed slip damping fades in [m/s]. Pacejka sec. 8.2.2 (MF-Tyre VXLOW about 1 m/s).">
      <Real unit="m/s" start="1.0"/>
    </ScalarVariable>
    <!-- 109 -->
    <ScalarVariable name="k_v_low" valueReference="244" causality="parameter" variability="fixed" description="Low-speed slip damping [N/(m/s)]: damps the tire-spring/wheel mode at standstill, Pacejka sec. 8.2.2; chosen for about 0.5 damping of that mode.">
      <Real unit="N.s/m" start="1500.0"/>
    </ScalarVariable>
    <!-- 110 -->
    <ScalarVariable name="f_roll" valueReference="245" causality="parameter" variability="fixed" description="Rolling resistance coefficient [-]: 0.015, radial truck tire on paved road (Gillespie, Fundamentals of Vehicle Dynamics, Fig. 4.4).">
      <Real unit="1" start="0.015"/>
    </ScalarVariable>
    <!-- 111 -->
    <ScalarVariable name="CdA" valueReference="246" causality="parameter" variability="fixed" description="Drag area C_d A [m^2]: C_d 0.7 times 3.6 m^2 frontal area of a HMMWV (2.16 m wide, 1.83 m high).">
      <Real unit="m2" start="2.52"/>
    </ScalarVariable>
    <!-- 112 -->
    <ScalarVariable name="rho_air" valueReference="247" causality="parameter" variability="fixed" description="Air density [kg/m^3]. ISA sea level.">
      <Real unit="kg/m3" start="1.225"/>
    </ScalarVariable>
    <!-- 113 -->
    <ScalarVariable name="g" valueReference="248" causality="parameter" variability="fixed" description="Gravity [m/s^2].">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- 114 -->
    <ScalarVariable name="I_engine" valueReference="249" causality="parameter" variability="fixed" description="Engine + flywheel inertia [kg m^2]. 6.5 L V8 diesel, Chrono HMMWV powertrain data (motor block inertia about 0.5 kg m^2 plus flywheel).">
      <Real unit="kg.m2" start="0.8"/>
    </ScalarVariable>
    <!-- 115 -->
    <ScalarVariable name="I_turbine" valueReference="250" causality="parameter" variability="fixed" description="Turbine + transmission inertia seen at the turbine [kg m^2]. CHR order of magnitude.">
      <Real unit="kg.m2" start="0.25"/>
    </ScalarVariable>
    <!-- 116 -->
    <ScalarVariable name="engine_torque_scale" valueReference="251" causality="parameter" variability="fixed" description="Scaling of the full-load engine torque map [-]. 1 = CHR map; a calibration knob of the acceleration limit (eq. 6.17).">
      <Real unit="1" start="1.0"/>
    </ScalarVariable>
    <!-- 117 -->
    <ScalarVariable name="tc_K_0" valueReference="252" causality="parameter" variability="fixed" description="Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16, 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near coupling), found with the full-throttle upshift speeds by the coordinate search of fmu-plant/examples/calib_accel.rs so that the full-throttle acceleration follows eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.">
      <Real start="28.0"/>
    </ScalarVariable>
    <!-- 118 -->
    <ScalarVariable name="tc_K_025" valueReference="253" causality="parameter" variability="fixed" description="Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16, 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near coupling), found with the full-throttle upshift speeds by the coordinate search of fmu-plant/examples/calib_accel.rs so that the full-throttle acceleration follows eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.">
      <Real start="25.2"/>
    </ScalarVariable>
    <!-- 119 -->
    <ScalarVariable name="tc_K_05" valueReference="254" causality="parameter" variability="fixed" description="Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16, 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near coupling), found with the full-throttle upshift speeds by the coordinate search of fmu-plant/examples/calib_accel.rs so that the full-throttle acceleration follows eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.">
      <Real start="18.3"/>
    </ScalarVariable>
    <!-- 120 -->
    <ScalarVariable name="tc_K_075" valueReference="255" causality="parameter" variability="fixed" description="Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16, 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near coupling), found with the full-throttle upshift speeds by the coordinate search of fmu-plant/examples/calib_accel.rs so that the full-throttle acceleration follows eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.">
      <Real start="16.25"/>
    </ScalarVariable>
    <!-- 121 -->
    <ScalarVariable name="tc_K_09" valueReference="256" causality="parameter" variability="fixed" description="Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16, 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near coupling), found with the full-throttle upshift speeds by the coordinate search of fmu-plant/examples/calib_accel.rs so that the full-throttle acceleration follows eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.">
      <Real start="16.7"/>
    </ScalarVariable>
    <!-- 122 -->
    <ScalarVariable name="tc_K_1" valueReference="257" causality="parameter" variability="fixed" description="Torque-converter capacity factor K(w_r) at speed ratios 0, 0.25, 0.5, 0.75, 0.9 and 1.0 [rad/s / sqrt(N m)] (eq. 2.21; pump torque (w_pump / K)^2). CHR: 15, 15, 15, 16, 18, 35. CAL: 28, 25.2, 18.3, 16.25, 16.7, 35 (looser at stall, slightly tighter near coupling), found with the full-throttle upshift speeds by the coordinate search of fmu-plant/examples/calib_accel.rs so that the full-throttle acceleration follows eq. 6.17 (within 0.25 m/s^2 over 5-25 m/s, band 0.4) with a top speed of 28.9 m/s.">
      <Real start="35.0"/>
    </ScalarVariable>
    <!-- 123 -->
    <ScalarVariable name="omega_idle" valueReference="258" causality="parameter" variability="fixed" description="Engine idle speed [rad/s]: 750 rpm (6.5 L diesel).">
      <Real unit="rad/s" start="78.53981633974483"/>
    </ScalarVariable>
    <!-- 124 -->
    <ScalarVariable name="omega_gov_start" valueReference="259" causality="parameter" variability="fixed" description="Start of the governor fuel cut [rad/s]: 2800 rpm. CAL: puts the governed top speed in third gear near 29 m/s (Fig. 6.1); CHR cuts above about 2700 rpm.">
      <Real unit="rad/s" start="293.21531433504737"/>
    </ScalarVariable>
    <!-- 125 -->
    <ScalarVariable name="omega_gov_end" valueReference="260" causality="parameter" variability="fixed" description="End of the governor fuel cut (no fuel) [rad/s]: 2950 rpm.">
      <Real unit="rad/s" start="308.92327760299634"/>
    </ScalarVariable>
    <!-- 126 -->
    <ScalarVariable name="omega_idle_band" valueReference="261" causality="parameter" variability="fixed" description="Width of the idle fuel controller&#x27;s linear cut-off band [rad/s]: 100 rpm.">
      <Real unit="rad/s" start="10.471975511965976"/>
    </ScalarVariable>
    <!-- 127 -->
    <ScalarVariable name="tau_turbo" valueReference="262" causality="parameter" variability="fixed" description="Turbo lag time constant of the fuel path [s]: first-order delay of Sec. 2.2.3; 0.3 s, typical of a turbo diesel of this size.">
      <Real unit="s" start="0.3"/>
    </ScalarVariable>
    <!-- 128 -->
    <ScalarVariable name="engine_friction_0" valueReference="263" causality="parameter" variability="fixed" description="Engine friction torque at zero speed [N m] (motoring torque model T_f = a + b w).">
      <Real unit="N.m" start="30.0"/>
    </ScalarVariable>
    <!-- 129 -->
    <ScalarVariable name="engine_friction_1" valueReference="264" causality="parameter" variability="fixed" description="Engine friction torque per rad/s [N m s]. Motoring torque of about 90 N m at 2500 rpm.">
      <Real unit="N.m.s/rad" start="0.23"/>
    </ScalarVariable>
    <!-- 130 -->
    <ScalarVariable name="gear_ratio_1" valueReference="265" causality="parameter" variability="fixed" description="Gear ratios 1..4 [-]. GM 4L80-E.">
      <Real unit="1" start="2.48"/>
    </ScalarVariable>
    <!-- 131 -->
    <ScalarVariable name="gear_ratio_2" valueReference="266" causality="parameter" variability="fixed" description="Gear ratios 1..4 [-]. GM 4L80-E.">
      <Real unit="1" start="1.48"/>
    </ScalarVariable>
    <!-- 132 -->
    <ScalarVariable name="gear_ratio_3" valueReference="267" causality="parameter" variability="fixed" description="Gear ratios 1..4 [-]. GM 4L80-E.">
      <Real unit="1" start="1.0"/>
    </ScalarVariable>
    <!-- 133 -->
    <ScalarVariable name="gear_ratio_4" valueReference="268" causality="parameter" variability="fixed" description="Gear ratios 1..4 [-]. GM 4L80-E.">
      <Real unit="1" start="0.75"/>
    </ScalarVariable>
    <!-- 134 -->
    <ScalarVariable name="gear_efficiency" valueReference="269" causality="parameter" variability="fixed" description="Gear efficiency of the transmission [-]. 0.95 typical of a planetary automatic.">
      <Real unit="1" start="0.95"/>
    </ScalarVariable>
    <!-- 135 -->
    <ScalarVariable name="churning_loss" valueReference="270" causality="parameter" variability="fixed" description="Churning loss at the turbine [N m s/rad]: 0.05 N m per rad/s, a few per cent at highway speed.">
      <Real unit="N.m.s/rad" start="0.05"/>
    </ScalarVariable>
    <!-- 136 -->
    <ScalarVariable name="k_shaft" valueReference="271" causality="parameter" variability="fixed" description="Driveshaft torsional stiffness at the transmission output [N m/rad].">
      <Real unit="N.m/rad" start="10000.0"/>
    </ScalarVariable>
    <!-- 137 -->
    <ScalarVariable name="b_shaft" valueReference="272" causality="parameter" variability="fixed" description="Driveshaft torsional damping [N m s/rad].">
      <Real unit="N.m.s/rad" start="25.0"/>
    </ScalarVariable>
    <!-- 138 -->
    <ScalarVariable name="r_differential" valueReference="273" causality="parameter" variability="fixed" description="Differential speed ratio including the geared hubs [-] (eq. 2.25-2.26): GM 2.73 x 1.92.">
      <Real unit="1" start="5.2416"/>
    </ScalarVariable>
    <!-- 139 -->
    <ScalarVariable name="e_differential" valueReference="274" causality="parameter" variability="fixed" description="Differential efficiency [-] (eq. 2.25). 0.95 typical of a hypoid + hub reduction.">
      <Real unit="1" start="0.95"/>
    </ScalarVariable>
    <!-- 140 -->
    <ScalarVariable name="shift_up_1_lo" valueReference="275" causality="parameter" variability="fixed" description="Upshift shaft speeds 1-&gt;2, 2-&gt;3, 3-&gt;4 at zero throttle [rad/s] (transmission output). Equivalent to 4, 8, 12 m/s road speed: w = U / R_t * r_differential.">
      <Real unit="rad/s" start="38.12072727272727"/>
    </ScalarVariable>
    <!-- 141 -->
    <ScalarVariable name="shift_up_2_lo" valueReference="276" causality="parameter" variability="fixed" description="Upshift shaft speeds 1-&gt;2, 2-&gt;3, 3-&gt;4 at zero throttle [rad/s] (transmission output). Equivalent to 4, 8, 12 m/s road speed: w = U / R_t * r_differential.">
      <Real unit="rad/s" start="76.24145454545454"/>
    </ScalarVariable>
    <!-- 142 -->
    <ScalarVariable name="shift_up_3_lo" valueReference="277" causality="parameter" variability="fixed" description="Upshift shaft speeds 1-&gt;2, 2-&gt;3, 3-&gt;4 at zero throttle [rad/s] (transmission output). Equivalent to 4, 8, 12 m/s road speed: w = U / R_t * r_differential.">
      <Real unit="rad/s" start="114.3621818181818"/>
    </ScalarVariable>
    <!-- 143 -->
    <ScalarVariable name="shift_up_1_hi" valueReference="278" causality="parameter" variability="fixed" description="Upshift shaft speeds at full throttle [rad/s]: 1-&gt;2 at 7.7 m/s and 2-&gt;3 at 19.4 m/s road speed (CAL, with the converter curve, see tc_K_0); 3-&gt;4 above the governed speed in third (31 m/s), so that full throttle holds third and the top speed is governor-limited near 29 m/s (Fig. 6.1).">
      <Real unit="rad/s" start="73.38239999999999"/>
    </ScalarVariable>
    <!-- 144 -->
    <ScalarVariable name="shift_up_2_hi" valueReference="279" causality="parameter" variability="fixed" description="Upshift shaft speeds at full throttle [rad/s]: 1-&gt;2 at 7.7 m/s and 2-&gt;3 at 19.4 m/s road speed (CAL, with the converter curve, see tc_K_0); 3-&gt;4 above the governed speed in third (31 m/s), so that full throttle holds third and the top speed is governor-limited near 29 m/s (Fig. 6.1).">
      <Real unit="rad/s" start="184.88552727272724"/>
    </ScalarVariable>
    <!-- 145 -->
    <ScalarVariable name="shift_up_3_hi" valueReference="280" causality="parameter" variability="fixed" description="Upshift shaft speeds at full throttle [rad/s]: 1-&gt;2 at 7.7 m/s and 2-&gt;3 at 19.4 m/s road speed (CAL, with the converter curve, see tc_K_0); 3-&gt;4 above the governed speed in third (31 m/s), so that full throttle holds third and the top speed is governor-limited near 29 m/s (Fig. 6.1).">
      <Real unit="rad/s" start="295.4356363636364"/>
    </ScalarVariable>
    <!-- 146 -->
    <ScalarVariable name="shift_hysteresis" valueReference="281" causality="parameter" variability="fixed" description="Downshift hysteresis on the shaft speed [rad/s]: 2 m/s road speed equivalent.">
      <Real unit="rad/s" start="19.060363636363636"/>
    </ScalarVariable>
    <!-- 147 -->
    <ScalarVariable name="shift_min_interval" valueReference="282" causality="parameter" variability="fixed" description="Minimum time between two shifts [s].">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
    <!-- 148 -->
    <ScalarVariable name="brake_pedal_force_max" valueReference="283" causality="parameter" variability="fixed" description="Pedal force at full brake command [N].">
      <Real unit="N" start="400.0"/>
    </ScalarVariable>
    <!-- 149 -->
    <ScalarVariable name="brake_booster_gain" valueReference="284" causality="parameter" variability="fixed" description="Vacuum booster gain [-].">
      <Real unit="1" start="10.0"/>
    </ScalarVariable>
    <!-- 150 -->
    <ScalarVariable name="brake_mc_area" valueReference="285" causality="parameter" variability="fixed" description="Master cylinder area [m^2]. GH (4.91e-4 m^2).">
      <Real unit="m2" start="0.000491"/>
    </ScalarVariable>
    <!-- 151 -->
    <ScalarVariable name="brake_mc_preload" valueReference="286" causality="parameter" variability="fixed" description="Master cylinder preload force [N].">
      <Real unit="N" start="80.0"/>
    </ScalarVariable>
    <!-- 152 -->
    <ScalarVariable name="brake_seal_friction" valueReference="287" causality="parameter" variability="fixed" description="Master cylinder seal friction [N]. GH (80 N).">
      <Real unit="N" start="80.0"/>
    </ScalarVariable>
    <!-- 153 -->
    <ScalarVariable name="brake_Cq" valueReference="288" causality="parameter" variability="fixed" description="Effective flow coefficient C_q [m^3/(s sqrt(Pa))] (eq. 2.27). GH 1.4 cm^3/(s sqrt(kPa)).">
      <Real start="4.427188724235731e-8"/>
    </ScalarVariable>
    <!-- 154 -->
    <ScalarVariable name="brake_pw_c1" valueReference="289" causality="parameter" variability="fixed" description="Cubic wheel-cylinder pressure P_w(V) = c1 V + c2 V^2 + c3 V^3 [Pa/m^3, Pa/m^6, Pa/m^9]: 180 kPa/cm^3 linear and 6 kPa/cm^9 cubic, full pressure (7.8 MPa) at 10 cm^3.">
      <Real unit="Pa/m3" start="180000000000.0"/>
    </ScalarVariable>
    <!-- 155 -->
    <ScalarVariable name="brake_pw_c2" valueReference="290" causality="parameter" variability="fixed" description="Cubic wheel-cylinder pressure P_w(V) = c1 V + c2 V^2 + c3 V^3 [Pa/m^3, Pa/m^6, Pa/m^9]: 180 kPa/cm^3 linear and 6 kPa/cm^9 cubic, full pressure (7.8 MPa) at 10 cm^3.">
      <Real unit="Pa/m6" start="0.0"/>
    </ScalarVariable>
    <!-- 156 -->
    <ScalarVariable name="brake_pw_c3" valueReference="291" causality="parameter" variability="fixed" description="Cubic wheel-cylinder pressure P_w(V) = c1 V + c2 V^2 + c3 V^3 [Pa/m^3, Pa/m^6, Pa/m^9]: 180 kPa/cm^3 linear and 6 kPa/cm^9 cubic, full pressure (7.8 MPa) at 10 cm^3.">
      <Real unit="Pa/m9" start="6e21"/>
    </ScalarVariable>
    <!-- 157 -->
    <ScalarVariable name="brake_P_po" valueReference="292" causality="parameter" variability="fixed" description="Push-out pressure P_po [Pa] (eq. 2.28). GH (10.7 kPa).">
      <Real unit="Pa" start="10700.0"/>
    </ScalarVariable>
    <!-- 158 -->
    <ScalarVariable name="brake_K_b" valueReference="293" causality="parameter" variability="fixed" description="Brake gain K_b [N m/Pa] per wheel (eq. 2.28). CAL: full pedal (7.8 MPa) gives 1530 N m per wheel, which reproduces the full-brake deceleration of eq. 6.18 (4.0 m/s^2 at 5 m/s, more at speed with the drag).">
      <Real unit="N.m/Pa" start="0.00019615384615384615"/>
    </ScalarVariable>
    <!-- 159 -->
    <ScalarVariable name="brake_dp_reg" valueReference="294" causality="parameter" variability="fixed" description="Pressure-difference regularisation of the square root in eq. 2.27 [Pa]: below it the flow is linear in the pressure difference, which keeps the ODE Lipschitz at equilibrium.">
      <Real unit="Pa" start="10000.0"/>
    </ScalarVariable>
    <!-- 160 -->
    <ScalarVariable name="brake_omega_eps" valueReference="295" causality="parameter" variability="fixed" description="Wheel speed below which the rolling-resistance torque fades linearly to zero [rad/s], so that it never drives a wheel backwards. (The brake holds a wheel at rest instead: static friction up to its capacity.)">
      <Real unit="rad/s" start="0.5"/>
    </ScalarVariable>
    <!-- 161 -->
    <ScalarVariable name="integrator_step" valueReference="296" causality="parameter" variability="fixed" description="Maximum internal integration step [s]: classical RK4 substeps of at most this size (5 ms: see the stability argument in plant.rs).">
      <Real unit="s" start="0.005"/>
    </ScalarVariable>
    <!-- 162 -->
    <ScalarVariable name="brake_torque" valueReference="1043" causality="output" variability="continuous" initial="calculated" description="Brake torque capacity at each wheel from the wheel-cylinder pressure, eq. 2.28 (plus torque-mode braking)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 163 -->
    <ScalarVariable name="wheel_torque" valueReference="1044" causality="output" variability="continuous" initial="calculated" description="Total driving torque delivered to the four wheels (powertrain eq. 2.25, or the torque command)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 164 -->
    <ScalarVariable name="state_u" valueReference="2000" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Longitudinal velocity of the CoG, body frame (eq. 2.1)">
      <Real unit="m/s" nominal="10"/>
    </ScalarVariable>
    <!-- 165 -->
    <ScalarVariable name="state_v" valueReference="2001" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Lateral velocity of the CoG, body frame (eq. 2.2)">
      <Real unit="m/s" nominal="1"/>
    </ScalarVariable>
    <!-- 166 -->
    <ScalarVariable name="state_w" valueReference="2002" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Vertical velocity of the sprung mass, body frame (eq. 2.3)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 167 -->
    <ScalarVariable name="state_p" valueReference="2003" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Roll rate (eq. 2.4)">
      <Real unit="rad/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 168 -->
    <ScalarVariable name="state_q" valueReference="2004" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Pitch rate (eq. 2.5)">
      <Real unit="rad/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 169 -->
    <ScalarVariable name="state_r" valueReference="2005" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Yaw rate (eq. 2.6)">
      <Real unit="rad/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 170 -->
    <ScalarVariable name="state_phi" valueReference="2006" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Roll angle (eq. 2.7)">
      <Real unit="rad" nominal="0.01"/>
    </ScalarVariable>
    <!-- 171 -->
    <ScalarVariable name="state_theta" valueReference="2007" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Pitch angle (eq. 2.8)">
      <Real unit="rad" nominal="0.01"/>
    </ScalarVariable>
    <!-- 172 -->
    <ScalarVariable name="state_psi" valueReference="2008" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Yaw angle (eq. 2.9)">
      <Real unit="rad" nominal="1"/>
    </ScalarVariable>
    <!-- 173 -->
    <ScalarVariable name="state_X" valueReference="2009" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Inertial x of the whole-vehicle CoG (eq. 2.10)">
      <Real unit="m" nominal="100"/>
    </ScalarVariable>
    <!-- 174 -->
    <ScalarVariable name="state_Y" valueReference="2010" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Inertial y of the whole-vehicle CoG (eq. 2.11)">
      <Real unit="m" nominal="100"/>
    </ScalarVariable>
    <!-- 175 -->
    <ScalarVariable name="state_Z" valueReference="2011" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Height of the sprung CoG (eq. 2.12)">
      <Real unit="m" nominal="1"/>
    </ScalarVariable>
    <!-- 176 -->
    <ScalarVariable name="state_x_susp_fl" valueReference="2012" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Suspension compression from the spring's free length, fl (eq. 2.14)">
      <Real unit="m" nominal="0.1"/>
    </ScalarVariable>
    <!-- 177 -->
    <ScalarVariable name="state_x_susp_fr" valueReference="2013" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Suspension compression from the spring's free length, fr (eq. 2.14)">
      <Real unit="m" nominal="0.1"/>
    </ScalarVariable>
    <!-- 178 -->
    <ScalarVariable name="state_x_susp_rl" valueReference="2014" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Suspension compression from the spring's free length, rl (eq. 2.14)">
      <Real unit="m" nominal="0.1"/>
    </ScalarVariable>
    <!-- 179 -->
    <ScalarVariable name="state_x_susp_rr" valueReference="2015" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Suspension compression from the spring's free length, rr (eq. 2.14)">
      <Real unit="m" nominal="0.1"/>
    </ScalarVariable>
    <!-- 180 -->
    <ScalarVariable name="state_w_u_fl" valueReference="2016" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Unsprung vertical velocity, body frame, fl (eq. 2.13)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 181 -->
    <ScalarVariable name="state_w_u_fr" valueReference="2017" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Unsprung vertical velocity, body frame, fr (eq. 2.13)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 182 -->
    <ScalarVariable name="state_w_u_rl" valueReference="2018" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Unsprung vertical velocity, body frame, rl (eq. 2.13)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 183 -->
    <ScalarVariable name="state_w_u_rr" valueReference="2019" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Unsprung vertical velocity, body frame, rr (eq. 2.13)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- 184 -->
    <ScalarVariable name="state_omega_fl" valueReference="2020" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Wheel spin, fl (eq. 2.15)">
      <Real unit="rad/s" nominal="10"/>
    </ScalarVariable>
    <!-- 185 -->
    <ScalarVariable name="state_omega_fr" valueReference="2021" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Wheel spin, fr (eq. 2.15)">
      <Real unit="rad/s" nominal="10"/>
    </ScalarVariable>
    <!-- 186 -->
    <ScalarVariable name="state_omega_rl" valueReference="2022" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Wheel spin, rl (eq. 2.15)">
      <Real unit="rad/s" nominal="10"/>
    </ScalarVariable>
    <!-- 187 -->
    <ScalarVariable name="state_omega_rr" valueReference="2023" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Wheel spin, rr (eq. 2.15)">
      <Real unit="rad/s" nominal="10"/>
    </ScalarVariable>
    <!-- 188 -->
    <ScalarVariable name="state_kappa_t_fl" valueReference="2024" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) slip ratio, fl (steady state eq. 2.19)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 189 -->
    <ScalarVariable name="state_kappa_t_fr" valueReference="2025" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) slip ratio, fr (steady state eq. 2.19)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 190 -->
    <ScalarVariable name="state_kappa_t_rl" valueReference="2026" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) slip ratio, rl (steady state eq. 2.19)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 191 -->
    <ScalarVariable name="state_kappa_t_rr" valueReference="2027" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) slip ratio, rr (steady state eq. 2.19)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 192 -->
    <ScalarVariable name="state_tan_alpha_t_fl" valueReference="2028" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) tangent of the slip angle, fl (steady state eq. 2.18)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 193 -->
    <ScalarVariable name="state_tan_alpha_t_fr" valueReference="2029" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) tangent of the slip angle, fr (steady state eq. 2.18)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 194 -->
    <ScalarVariable name="state_tan_alpha_t_rl" valueReference="2030" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) tangent of the slip angle, rl (steady state eq. 2.18)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 195 -->
    <ScalarVariable name="state_tan_alpha_t_rr" valueReference="2031" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Transient (relaxed) tangent of the slip angle, rr (steady state eq. 2.18)">
      <Real unit="1" nominal="0.01"/>
    </ScalarVariable>
    <!-- 196 -->
    <ScalarVariable name="state_omega_engine" valueReference="2032" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Engine (pump) speed (eq. 2.20)">
      <Real unit="rad/s" nominal="100"/>
    </ScalarVariable>
    <!-- 197 -->
    <ScalarVariable name="state_omega_turbine" valueReference="2033" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Turbine speed (eq. 2.24)">
      <Real unit="rad/s" nominal="100"/>
    </ScalarVariable>
    <!-- 198 -->
    <ScalarVariable name="state_fuel" valueReference="2034" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Fuel command after the turbo lag">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <!-- 199 -->
    <ScalarVariable name="state_shaft_twist" valueReference="2035" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Driveshaft twist">
      <Real unit="rad" nominal="0.01"/>
    </ScalarVariable>
    <!-- 200 -->
    <ScalarVariable name="state_V_brake" valueReference="2036" causality="local" variability="continuous" initial="calculated" description="Continuous state (Model Exchange): Wheel-cylinder fluid volume (eq. 2.27)">
      <Real unit="m3" nominal="1e-06"/>
    </ScalarVariable>
    <!-- 201 -->
    <ScalarVariable name="der_state_u" valueReference="2100" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_u">
      <Real unit="m/s2" derivative="164"/>
    </ScalarVariable>
    <!-- 202 -->
    <ScalarVariable name="der_state_v" valueReference="2101" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_v">
      <Real unit="m/s2" derivative="165"/>
    </ScalarVariable>
    <!-- 203 -->
    <ScalarVariable name="der_state_w" valueReference="2102" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_w">
      <Real unit="m/s2" derivative="166"/>
    </ScalarVariable>
    <!-- 204 -->
    <ScalarVariable name="der_state_p" valueReference="2103" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_p">
      <Real unit="rad/s2" derivative="167"/>
    </ScalarVariable>
    <!-- 205 -->
    <ScalarVariable name="der_state_q" valueReference="2104" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_q">
      <Real unit="rad/s2" derivative="168"/>
    </ScalarVariable>
    <!-- 206 -->
    <ScalarVariable name="der_state_r" valueReference="2105" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_r">
      <Real unit="rad/s2" derivative="169"/>
    </ScalarVariable>
    <!-- 207 -->
    <ScalarVariable name="der_state_phi" valueReference="2106" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_phi">
      <Real unit="rad/s" derivative="170"/>
    </ScalarVariable>
    <!-- 208 -->
    <ScalarVariable name="der_state_theta" valueReference="2107" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_theta">
      <Real unit="rad/s" derivative="171"/>
    </ScalarVariable>
    <!-- 209 -->
    <ScalarVariable name="der_state_psi" valueReference="2108" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_psi">
      <Real unit="rad/s" derivative="172"/>
    </ScalarVariable>
    <!-- 210 -->
    <ScalarVariable name="der_state_X" valueReference="2109" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_X">
      <Real unit="m/s" derivative="173"/>
    </ScalarVariable>
    <!-- 211 -->
    <ScalarVariable name="der_state_Y" valueReference="2110" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_Y">
      <Real unit="m/s" derivative="174"/>
    </ScalarVariable>
    <!-- 212 -->
    <ScalarVariable name="der_state_Z" valueReference="2111" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_Z">
      <Real unit="m/s" derivative="175"/>
    </ScalarVariable>
    <!-- 213 -->
    <ScalarVariable name="der_state_x_susp_fl" valueReference="2112" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_x_susp_fl">
      <Real unit="m/s" derivative="176"/>
    </ScalarVariable>
    <!-- 214 -->
    <ScalarVariable name="der_state_x_susp_fr" valueReference="2113" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_x_susp_fr">
      <Real unit="m/s" derivative="177"/>
    </ScalarVariable>
    <!-- 215 -->
    <ScalarVariable name="der_state_x_susp_rl" valueReference="2114" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_x_susp_rl">
      <Real unit="m/s" derivative="178"/>
    </ScalarVariable>
    <!-- 216 -->
    <ScalarVariable name="der_state_x_susp_rr" valueReference="2115" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_x_susp_rr">
      <Real unit="m/s" derivative="179"/>
    </ScalarVariable>
    <!-- 217 -->
    <ScalarVariable name="der_state_w_u_fl" valueReference="2116" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_w_u_fl">
      <Real unit="m/s2" derivative="180"/>
    </ScalarVariable>
    <!-- 218 -->
    <ScalarVariable name="der_state_w_u_fr" valueReference="2117" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_w_u_fr">
      <Real unit="m/s2" derivative="181"/>
    </ScalarVariable>
    <!-- 219 -->
    <ScalarVariable name="der_state_w_u_rl" valueReference="2118" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_w_u_rl">
      <Real unit="m/s2" derivative="182"/>
    </ScalarVariable>
    <!-- 220 -->
    <ScalarVariable name="der_state_w_u_rr" valueReference="2119" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_w_u_rr">
      <Real unit="m/s2" derivative="183"/>
    </ScalarVariable>
    <!-- 221 -->
    <ScalarVariable name="der_state_omega_fl" valueReference="2120" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_omega_fl">
      <Real unit="rad/s2" derivative="184"/>
    </ScalarVariable>
    <!-- 222 -->
    <ScalarVariable name="der_state_omega_fr" valueReference="2121" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_omega_fr">
      <Real unit="rad/s2" derivative="185"/>
    </ScalarVariable>
    <!-- 223 -->
    <ScalarVariable name="der_state_omega_rl" valueReference="2122" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_omega_rl">
      <Real unit="rad/s2" derivative="186"/>
    </ScalarVariable>
    <!-- 224 -->
    <ScalarVariable name="der_state_omega_rr" valueReference="2123" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_omega_rr">
      <Real unit="rad/s2" derivative="187"/>
    </ScalarVariable>
    <!-- 225 -->
    <ScalarVariable name="der_state_kappa_t_fl" valueReference="2124" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_kappa_t_fl">
      <Real unit="1/s" derivative="188"/>
    </ScalarVariable>
    <!-- 226 -->
    <ScalarVariable name="der_state_kappa_t_fr" valueReference="2125" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_kappa_t_fr">
      <Real unit="1/s" derivative="189"/>
    </ScalarVariable>
    <!-- 227 -->
    <ScalarVariable name="der_state_kappa_t_rl" valueReference="2126" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_kappa_t_rl">
      <Real unit="1/s" derivative="190"/>
    </ScalarVariable>
    <!-- 228 -->
    <ScalarVariable name="der_state_kappa_t_rr" valueReference="2127" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_kappa_t_rr">
      <Real unit="1/s" derivative="191"/>
    </ScalarVariable>
    <!-- 229 -->
    <ScalarVariable name="der_state_tan_alpha_t_fl" valueReference="2128" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_tan_alpha_t_fl">
      <Real unit="1/s" derivative="192"/>
    </ScalarVariable>
    <!-- 230 -->
    <ScalarVariable name="der_state_tan_alpha_t_fr" valueReference="2129" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_tan_alpha_t_fr">
      <Real unit="1/s" derivative="193"/>
    </ScalarVariable>
    <!-- 231 -->
    <ScalarVariable name="der_state_tan_alpha_t_rl" valueReference="2130" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_tan_alpha_t_rl">
      <Real unit="1/s" derivative="194"/>
    </ScalarVariable>
    <!-- 232 -->
    <ScalarVariable name="der_state_tan_alpha_t_rr" valueReference="2131" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_tan_alpha_t_rr">
      <Real unit="1/s" derivative="195"/>
    </ScalarVariable>
    <!-- 233 -->
    <ScalarVariable name="der_state_omega_engine" valueReference="2132" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_omega_engine">
      <Real unit="rad/s2" derivative="196"/>
    </ScalarVariable>
    <!-- 234 -->
    <ScalarVariable name="der_state_omega_turbine" valueReference="2133" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_omega_turbine">
      <Real unit="rad/s2" derivative="197"/>
    </ScalarVariable>
    <!-- 235 -->
    <ScalarVariable name="der_state_fuel" valueReference="2134" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_fuel">
      <Real unit="1/s" derivative="198"/>
    </ScalarVariable>
    <!-- 236 -->
    <ScalarVariable name="der_state_shaft_twist" valueReference="2135" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_shaft_twist">
      <Real unit="rad/s" derivative="199"/>
    </ScalarVariable>
    <!-- 237 -->
    <ScalarVariable name="der_state_V_brake" valueReference="2136" causality="local" variability="continuous" initial="calculated" description="Time derivative of state_V_brake">
      <Real unit="m3/s" derivative="200"/>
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
      <Unknown index="162"/>
      <Unknown index="163"/>
    </Outputs>
    <Derivatives>
      <Unknown index="201" dependencies="1 164 165 166 167 168 169 170 171 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="202" dependencies="1 164 165 166 167 168 169 170 171 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="203" dependencies="1 164 165 166 167 168 169 170 171 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="204" dependencies="1 164 165 166 167 168 169 170 171 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="205" dependencies="1 164 165 166 167 168 169 170 171 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="206" dependencies="1 164 165 167 168 169 170 171 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195"/>
      <Unknown index="207" dependencies="167 168 169 170 171"/>
      <Unknown index="208" dependencies="168 169 170"/>
      <Unknown index="209" dependencies="168 169 170 171"/>
      <Unknown index="210" dependencies="164 165 166 170 171 172"/>
      <Unknown index="211" dependencies="164 165 166 170 171 172"/>
      <Unknown index="212" dependencies="164 165 166 170 171"/>
      <Unknown index="213" dependencies="166 167 168 180"/>
      <Unknown index="214" dependencies="166 167 168 181"/>
      <Unknown index="215" dependencies="166 167 168 182"/>
      <Unknown index="216" dependencies="166 167 168 183"/>
      <Unknown index="217" dependencies="1 164 165 166 167 168 169 170 171 175 176 180 184 188 192"/>
      <Unknown index="218" dependencies="1 164 165 166 167 168 169 170 171 175 177 181 185 189 193"/>
      <Unknown index="219" dependencies="164 165 166 167 168 169 170 171 175 178 182 186 190 194"/>
      <Unknown index="220" dependencies="164 165 166 167 168 169 170 171 175 179 183 187 191 195"/>
      <Unknown index="221" dependencies="1 4 164 165 167 168 169 170 171 175 176 180 184 185 186 187 188 192 197 199 200"/>
      <Unknown index="222" dependencies="1 4 164 165 167 168 169 170 171 175 177 181 184 185 186 187 189 193 197 199 200"/>
      <Unknown index="223" dependencies="4 164 165 167 168 169 170 171 175 178 182 184 185 186 187 190 194 197 199 200"/>
      <Unknown index="224" dependencies="4 164 165 167 168 169 170 171 175 179 183 184 185 186 187 191 195 197 199 200"/>
      <Unknown index="225" dependencies="1 164 165 169 184 188"/>
      <Unknown index="226" dependencies="1 164 165 169 185 189"/>
      <Unknown index="227" dependencies="164 169 186 190"/>
      <Unknown index="228" dependencies="164 169 187 191"/>
      <Unknown index="229" dependencies="1 164 165 169 192"/>
      <Unknown index="230" dependencies="1 164 165 169 193"/>
      <Unknown index="231" dependencies="164 165 169 194"/>
      <Unknown index="232" dependencies="164 165 169 195"/>
      <Unknown index="233" dependencies="196 197 198"/>
      <Unknown index="234" dependencies="184 185 186 187 196 197 199"/>
      <Unknown index="235" dependencies="2 196 198"/>
      <Unknown index="236" dependencies="184 185 186 187 197"/>
      <Unknown index="237" dependencies="3 200"/>
    </Derivatives>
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
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
      <Unknown index="194"/>
      <Unknown index="195"/>
      <Unknown index="196"/>
      <Unknown index="197"/>
      <Unknown index="198"/>
      <Unknown index="199"/>
      <Unknown index="200"/>
      <Unknown index="201"/>
      <Unknown index="202"/>
      <Unknown index="203"/>
      <Unknown index="204"/>
      <Unknown index="205"/>
      <Unknown index="206"/>
      <Unknown index="207"/>
      <Unknown index="208"/>
      <Unknown index="209"/>
      <Unknown index="210"/>
      <Unknown index="211"/>
      <Unknown index="212"/>
      <Unknown index="213"/>
      <Unknown index="214"/>
      <Unknown index="215"/>
      <Unknown index="216"/>
      <Unknown index="217"/>
      <Unknown index="218"/>
      <Unknown index="219"/>
      <Unknown index="220"/>
      <Unknown index="221"/>
      <Unknown index="222"/>
      <Unknown index="223"/>
      <Unknown index="224"/>
      <Unknown index="225"/>
      <Unknown index="226"/>
      <Unknown index="227"/>
      <Unknown index="228"/>
      <Unknown index="229"/>
      <Unknown index="230"/>
      <Unknown index="231"/>
      <Unknown index="232"/>
      <Unknown index="233"/>
      <Unknown index="234"/>
      <Unknown index="235"/>
      <Unknown index="236"/>
      <Unknown index="237"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
