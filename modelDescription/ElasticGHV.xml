<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ElasticGHV" guid="{3c87f026-4ea4-82cf-9a7f-a2891055f5f9}" description="Elastic generic hypersonic vehicle, Yan eqs. (1)-(4), calibrated to the paper&apos;s Tables I and II" author="the ghv-fmi authors" version="0.1.0" copyright="Copyright (c) 2026 the ghv-fmi authors" license="MIT OR Apache-2.0" generationTool="ghv-fmi" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ElasticGHV" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N*m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m/s^2/rad">
      <BaseUnit m="1" s="-2" rad="-1"/>
    </Unit>
    <Unit name="1/s^2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="m/s/rad">
      <BaseUnit m="1" s="-1" rad="-1"/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
    </Unit>
    <Unit name="rad/m/s">
      <BaseUnit m="-1" s="-1" rad="1"/>
    </Unit>
    <Unit name="m/rad">
      <BaseUnit m="1" rad="-1"/>
    </Unit>
    <Unit name="rad/m/s^2">
      <BaseUnit m="-1" s="-2" rad="1"/>
    </Unit>
    <Unit name="m/s^2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s^2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="m^3/s^2">
      <BaseUnit m="3" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg*m^2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m^2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="1/rad">
      <BaseUnit rad="-1"/>
    </Unit>
    <Unit name="1/Mach">
      <BaseUnit/>
    </Unit>
    <Unit name="1/rad^2">
      <BaseUnit rad="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning, with the reason; on from instantiation"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard, with the reason"/>
    <Category name="logStatusError" description="Calls that return fmi2Error, with the reason; always logged"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal (an internal fault), with the reason; always logged"/>
    <Category name="logAll" description="All messages; enabling it enables every category"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="400" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="throttle" valueReference="1" description="δ_T, throttle setting, eq. (2); saturates at 0 and 1 (fmi2Warning); start = trim at the default V0, h0, gamma0 (trim_throttle is the trim at the V0, h0, gamma0 set)" causality="input" variability="continuous">
      <Real min="0" max="1" start="0.06299999999999827"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="elevon" valueReference="2" description="δ_e,r, rigid elevon deflection (trailing edge down positive), eq. (2); saturates at ±20° (fmi2Warning); start = trim at the default V0, h0, gamma0 (trim_elevon is the trim at the V0, h0, gamma0 set)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" min="-0.3490658503988659" max="0.3490658503988659" start="-0.1376192115199706"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="V" valueReference="10" description="V, speed, eq. (1)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="gamma" valueReference="11" description="γ, flight-path angle, eq. (1)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="h" valueReference="12" description="h, altitude, eq. (1)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="alpha" valueReference="13" description="α_r, rigid angle of attack, eq. (1)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="q" valueReference="14" description="q, pitch rate, eq. (1)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="eta1" valueReference="15" description="η_1, first bending mode amplitude (hinge displacement), eq. (3)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="eta2" valueReference="16" description="η_2, second bending mode amplitude (hinge displacement), eq. (3)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="eta3" valueReference="17" description="η_3, third bending mode amplitude (hinge displacement), eq. (3)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="eta1_dot" valueReference="18" description="dη_1/dt, eq. (3)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="eta2_dot" valueReference="19" description="dη_2/dt, eq. (3)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="eta3_dot" valueReference="20" description="dη_3/dt, eq. (3)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="alpha_eff" valueReference="30" description="α = α_r + Σ τ_n,i η_i, effective angle of attack, eq. (4)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="elevon_eff" valueReference="31" description="δ_e = δ_e,r + Σ τ_t,i η_i, effective elevon deflection, eq. (4)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="fore_body_deformation" valueReference="32" description="Σ τ_n,i η_i, elastic angle of attack, eq. (4)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="aft_body_deformation" valueReference="33" description="Σ τ_t,i η_i, elastic elevon deflection, eq. (4)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="Mach" valueReference="34" description="Ma = V/a(h), US-76 speed of sound, eq. (2)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="qbar" valueReference="35" description="q̄ = ½ρV², dynamic pressure, eq. (2)" causality="output" variability="continuous">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="L" valueReference="36" description="L = q̄ S C_L, lift, eq. (2)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="D" valueReference="37" description="D = q̄ S C_D, drag, eq. (2)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="T" valueReference="38" description="T = q̄ S C_T, thrust, eq. (2)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="My" valueReference="39" description="M_y = q̄ S c̄ C_M + z_T T, pitching moment, eq. (2)" causality="output" variability="continuous">
      <Real unit="N*m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="P" valueReference="40" description="P = q̄ S C_Pδ (α + δ_e), normal force at the elevon hinge, eq. (3)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="V0" valueReference="100" description="initial speed; the plant starts at its trim there (AdaptivePIF&apos;s V_trim)" causality="parameter" variability="fixed">
      <Real unit="m/s" min="2.2250738585072014e-308" start="3026"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="h0" valueReference="101" description="initial altitude; the plant starts at its trim there (AdaptivePIF&apos;s h_trim)" causality="parameter" variability="fixed">
      <Real unit="m" min="2.2250738585072014e-308" max="85999.952906242" start="30000"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="gamma0" valueReference="102" description="initial flight-path angle; the plant starts at its trim there (AdaptivePIF&apos;s gamma_trim)" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" min="-1.5707963267948963" max="1.5707963267948963" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="max_step" valueReference="103" description="largest RK4 sub-step inside one communication step" causality="parameter" variability="fixed">
      <Real unit="s" min="2.2250738585072014e-308" start="0.001"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="trim_throttle" valueReference="200" description="δ_T of the trim at (V0, h0, gamma0) (AdaptivePIF&apos;s throttle_trim)" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="trim_elevon" valueReference="201" description="δ_e,r of the trim at (V0, h0, gamma0) (AdaptivePIF&apos;s elevon_trim)" causality="calculatedParameter" variability="fixed">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="trim_alpha" valueReference="202" description="α_r of the trim at (V0, h0, gamma0) (AdaptivePIF&apos;s alpha_trim)" causality="calculatedParameter" variability="fixed">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="A0_11" valueReference="210" description="rigid model at the trim: d(dV/dt)/dV" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="A0_12" valueReference="211" description="rigid model at the trim: d(dV/dt)/dgamma" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s^2/rad"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="A0_13" valueReference="212" description="rigid model at the trim: d(dV/dt)/dh" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="A0_14" valueReference="213" description="rigid model at the trim: d(dV/dt)/dalpha" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s^2/rad"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="A0_15" valueReference="214" description="rigid model at the trim: d(dV/dt)/dq" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="A0_21" valueReference="215" description="rigid model at the trim: d(dgamma/dt)/dV" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/m"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="A0_22" valueReference="216" description="rigid model at the trim: d(dgamma/dt)/dgamma" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="A0_23" valueReference="217" description="rigid model at the trim: d(dgamma/dt)/dh" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/m/s"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="A0_24" valueReference="218" description="rigid model at the trim: d(dgamma/dt)/dalpha" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="A0_25" valueReference="219" description="rigid model at the trim: d(dgamma/dt)/dq" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="A0_31" valueReference="220" description="rigid model at the trim: d(dh/dt)/dV" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="A0_32" valueReference="221" description="rigid model at the trim: d(dh/dt)/dgamma" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="A0_33" valueReference="222" description="rigid model at the trim: d(dh/dt)/dh" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="A0_34" valueReference="223" description="rigid model at the trim: d(dh/dt)/dalpha" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="A0_35" valueReference="224" description="rigid model at the trim: d(dh/dt)/dq" causality="calculatedParameter" variability="fixed">
      <Real unit="m/rad"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="A0_41" valueReference="225" description="rigid model at the trim: d(dalpha/dt)/dV" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/m"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="A0_42" valueReference="226" description="rigid model at the trim: d(dalpha/dt)/dgamma" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="A0_43" valueReference="227" description="rigid model at the trim: d(dalpha/dt)/dh" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/m/s"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="A0_44" valueReference="228" description="rigid model at the trim: d(dalpha/dt)/dalpha" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="A0_45" valueReference="229" description="rigid model at the trim: d(dalpha/dt)/dq" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="A0_51" valueReference="230" description="rigid model at the trim: d(dq/dt)/dV" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/m/s"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="A0_52" valueReference="231" description="rigid model at the trim: d(dq/dt)/dgamma" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="A0_53" valueReference="232" description="rigid model at the trim: d(dq/dt)/dh" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/m/s^2"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="A0_54" valueReference="233" description="rigid model at the trim: d(dq/dt)/dalpha" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="A0_55" valueReference="234" description="rigid model at the trim: d(dq/dt)/dq" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="B0_11" valueReference="240" description="rigid model at the trim: d(dV/dt)/dthrottle" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s^2"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="B0_12" valueReference="241" description="rigid model at the trim: d(dV/dt)/delevon" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s^2/rad"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="B0_21" valueReference="242" description="rigid model at the trim: d(dgamma/dt)/dthrottle" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="B0_22" valueReference="243" description="rigid model at the trim: d(dgamma/dt)/delevon" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="B0_31" valueReference="244" description="rigid model at the trim: d(dh/dt)/dthrottle" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="B0_32" valueReference="245" description="rigid model at the trim: d(dh/dt)/delevon" causality="calculatedParameter" variability="fixed">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="B0_41" valueReference="246" description="rigid model at the trim: d(dalpha/dt)/dthrottle" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="B0_42" valueReference="247" description="rigid model at the trim: d(dalpha/dt)/delevon" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="B0_51" valueReference="248" description="rigid model at the trim: d(dq/dt)/dthrottle" causality="calculatedParameter" variability="fixed">
      <Real unit="rad/s^2"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="B0_52" valueReference="249" description="rigid model at the trim: d(dq/dt)/delevon" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="mu" valueReference="300" description="μ, gravitational parameter, eq. (1)" causality="parameter" variability="fixed">
      <Real unit="m^3/s^2" min="2.2250738585072014e-308" start="398600441800000"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="R_E" valueReference="301" description="R_E, Earth radius in r = h + R_E, eq. (1)" causality="parameter" variability="fixed">
      <Real unit="m" min="2.2250738585072014e-308" start="6371000"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="m" valueReference="302" description="m, vehicle mass, eq. (1)" causality="parameter" variability="fixed">
      <Real unit="kg" min="2.2250738585072014e-308" start="43781.70882"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="Iyy" valueReference="303" description="I_y, pitch moment of inertia, eq. (1)" causality="parameter" variability="fixed">
      <Real unit="kg*m^2" min="2.2250738585072014e-308" start="6779089.742954688"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="cbar" valueReference="304" description="c̄, mean aerodynamic chord, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="m" min="2.2250738585072014e-308" start="5.1816"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="zT" valueReference="305" description="z_T, thrust moment arm" causality="parameter" variability="fixed">
      <Real unit="m" start="2.548128"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="L_beam" valueReference="306" description="L, length of the free-free beam of eq. (3)" causality="parameter" variability="fixed">
      <Real unit="m" min="2.2250738585072014e-308" start="30.48"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="S" valueReference="307" description="S, reference area, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="m^2" min="2.2250738585072014e-308" start="27.991501809015094"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="Mach_ref" valueReference="308" description="reference Mach of ΔM = Ma − Mach_ref" causality="parameter" variability="fixed">
      <Real min="2.2250738585072014e-308" start="10"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="CL0" valueReference="309" description="C_L0 of C_L, eq. (2)" causality="parameter" variability="fixed">
      <Real start="0.23968600728435038"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="CL_a" valueReference="310" description="C_Lα of C_L, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="4.6773"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="CL_de" valueReference="311" description="C_Lδ of C_L, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="0.76224"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="CL_M" valueReference="312" description="C_LM of C_L, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/Mach" start="0"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="CD0" valueReference="313" description="C_D0 of C_D, eq. (2)" causality="parameter" variability="fixed">
      <Real start="0.010131"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="CD_a" valueReference="314" description="C_Dα of C_D, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="-0.045315"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="CD_a2" valueReference="315" description="C_Dα2 of C_D, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad^2" start="5.8224"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="CD_de" valueReference="316" description="C_Dδ of C_D, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="0.00027699"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="CD_de2" valueReference="317" description="C_Dδ2 of C_D, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad^2" start="0.81993"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="CD_M" valueReference="318" description="C_DM of C_D, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/Mach" start="0"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="CT_c1" valueReference="319" description="c1 (α³ δ_T) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="-11.086176470588235"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="CT_c2" valueReference="320" description="c2 (α³) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="-1.0948529411764707"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="CT_c3" valueReference="321" description="c3 (α² δ_T) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="0.7886470588235294"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="CT_c4" valueReference="322" description="c4 (α²) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="-0.5081470588235294"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="CT_c5" valueReference="323" description="c5 (α δ_T) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="1.0453529411764706"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="CT_c6" valueReference="324" description="c6 (α) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="-0.0712235294117647"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="CT_c7" valueReference="325" description="c7 (δ_T) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="0.18760294117647058"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="CT_c8" valueReference="326" description="c8 (constant) of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real start="-0.0029676470588235297"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="k_T" valueReference="327" description="k_T, scale of the throttle-dependent part of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real min="2.2250738585072014e-308" start="2.3325215806390354"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="CT_M" valueReference="328" description="C_TM of C_T, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/Mach" start="-0.0021102535938822596"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="CM0" valueReference="329" description="C_M0 of C_M, eq. (2)" causality="parameter" variability="fixed">
      <Real start="-0.19953315794498064"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="CM_a" valueReference="330" description="C_Mα of C_M, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="3.8672015043252412"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="CM_a2" valueReference="331" description="C_Mα2 of C_M, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad^2" start="6.2926"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="CM_de" valueReference="332" description="C_Mδ of C_M, eq. (2)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="-1.2897"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="C_Pde" valueReference="333" description="C_Pδ, hinge normal-force slope of P, eq. (3)" causality="parameter" variability="fixed">
      <Real unit="1/rad" start="0.2339338290905437"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="k_n" valueReference="334" description="k_n: τ_n,i = k_n φ̃_i&apos;(0), eq. (4)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="k_t" valueReference="335" description="k_t: τ_t,i = −k_t φ̃_i&apos;(L), eq. (4)" causality="parameter" variability="fixed">
      <Real start="1.012855649188684"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="Mgen_frac" valueReference="336" description="M_i/m, generalized modal mass fraction, eq. (3)" causality="parameter" variability="fixed">
      <Real min="2.2250738585072014e-308" start="0.25"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="omega1" valueReference="337" description="ω_1, in-vacuo frequency of mode 1, eq. (3)" causality="parameter" variability="fixed">
      <Real unit="rad/s" min="2.2250738585072014e-308" start="20.225102613575597"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="omega2" valueReference="338" description="ω_2, in-vacuo frequency of mode 2, eq. (3)" causality="parameter" variability="fixed">
      <Real unit="rad/s" min="2.2250738585072014e-308" start="58.80126210393992"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="omega3" valueReference="339" description="ω_3, in-vacuo frequency of mode 3, eq. (3)" causality="parameter" variability="fixed">
      <Real unit="rad/s" min="2.2250738585072014e-308" start="115.84772617382117"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="zeta1" valueReference="340" description="ζ_1, damping ratio of mode 1, eq. (3)" causality="parameter" variability="fixed">
      <Real min="0" start="0.0097940696398282"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="zeta2" valueReference="341" description="ζ_2, damping ratio of mode 2, eq. (3)" causality="parameter" variability="fixed">
      <Real min="0" start="0.01003759545096953"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="zeta3" valueReference="342" description="ζ_3, damping ratio of mode 3, eq. (3)" causality="parameter" variability="fixed">
      <Real min="0" start="0.010012795901804624"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="15" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="21" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="22" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="23" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="24" dependencies="2" dependenciesKind="dependent"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
