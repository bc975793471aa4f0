<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AdaptivePIF" guid="{01c2e231-bf6d-8e74-91ec-73db6bde2bca}" description="Adaptive PIF velocity/altitude tracker with robust pole assignment (Yan, eqs. 5-33)" author="the ghv-fmi authors" version="0.1.0" copyright="Copyright (c) 2026 the ghv-fmi authors" license="MIT OR Apache-2.0" generationTool="ghv-fmi" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AdaptivePIF" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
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
    <ScalarVariable name="V" valueReference="1" description="measured airspeed V" causality="input" variability="continuous">
      <Real unit="m/s" start="3026"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="gamma" valueReference="2" description="measured flight-path angle gamma" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="h" valueReference="3" description="measured altitude h" causality="input" variability="continuous">
      <Real unit="m" start="30000"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="alpha" valueReference="4" description="measured rigid angle of attack alpha_r" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.001434660644838835"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="q" valueReference="5" description="measured pitch rate q" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="V_ref" valueReference="6" description="raw airspeed command (absolute), filtered by eq. 33" causality="input" variability="continuous">
      <Real unit="m/s" min="2.2250738585072014e-308" max="11185.999999999998" start="3026"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="h_ref" valueReference="7" description="raw altitude command (absolute), filtered by eq. 33" causality="input" variability="continuous">
      <Real unit="m" min="2.2250738585072014e-308" max="85999.952906242" start="30000"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="throttle_cmd" valueReference="10" description="throttle command delta_T = u0 + du" causality="output" variability="discrete">
      <Real/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="elevon_cmd" valueReference="11" description="rigid elevon command delta_e,r = u0 + du" causality="output" variability="discrete">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="V_star" valueReference="12" description="filtered airspeed command V* (eq. 33)" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="h_star" valueReference="13" description="filtered altitude command h* (eq. 33)" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="V_err" valueReference="14" description="tracking error V - V* (input V against V_star)" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="h_err" valueReference="15" description="tracking error h - h* (input h against h_star)" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="kappa_X" valueReference="16" description="condition number kappa_2(X) of the design in use" causality="output" variability="discrete">
      <Real/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="eq25_bound" valueReference="17" description="robustness bound min Re(-lambda)/kappa_2(X), eq. 25" causality="output" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="designs" valueReference="18" description="accepted designs, the initial one included" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="designs_rejected" valueReference="19" description="rejected designs (gain and G kept)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="designs_skipped" valueReference="21" description="due redesigns skipped: the model moved less than redesign_tolerance" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="saturated" valueReference="20" description="the actuator clip acted in the last step" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="theta_drift" valueReference="22" description="identified model&apos;s move from [A0 B0]: |Theta - Theta0|_F / |Theta0|_F in design coordinates (as redesign_tolerance)" causality="output" variability="discrete">
      <Real/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="method" valueReference="30" description="1 = robust KNV/Tits-Yang (M1), 2 = rank-one (M2), 3 = unoptimised KNV (M2b)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="adapt" valueReference="31" description="on-line identification and redesign; false = fixed gains from A0, B0" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="alpha_id" valueReference="32" description="gradient gain alpha of eq. 32 (0 &lt; alpha &lt; 2)" causality="parameter" variability="fixed" initial="exact">
      <Real min="2.2250738585072014e-308" max="1.9999999999999998" start="0.001"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="c_id" valueReference="33" description="normalisation c of eq. 32 (c &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real min="2.2250738585072014e-308" start="1"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="lambda_id" valueReference="34" description="filter pole lambda of Lambda(s) = s + lambda, eq. 31 (lambda &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="2.2250738585072014e-308" start="5"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="redesign_every" valueReference="35" description="redesign every this many steps" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" start="1"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="redesign_tolerance" valueReference="40" description="skip a due redesign while the identified [A B] (design coordinates) moved less than this, relative, since the design in use; 0 = never skip" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="scaled_regressor" valueReference="36" description="gradient in design-scaled regressor coordinates; false = raw SI (the paper)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="m2_k0" valueReference="37" description="M2 integrator pre-gain K0[0,5] = K0[1,6] (design coordinates)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="m2_q1" valueReference="38" description="M2 input direction q, throttle component (design coordinates)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.7071067811865476"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="m2_q2" valueReference="39" description="M2 input direction q, elevon component (design coordinates)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.7071067811865476"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="command_omega" valueReference="41" description="bandwidth omega of the command filter P(s) = omega^2/(s + omega)^2, eq. 33 (critically damped)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="1e-6" max="1000" start="0.05"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="pole_1_re" valueReference="60" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-0.1"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="pole_2_re" valueReference="61" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-0.5"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="pole_3_re" valueReference="62" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-1"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="pole_4_re" valueReference="63" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-2"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="pole_5_re" valueReference="64" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-2"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="pole_6_re" valueReference="65" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-2"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="pole_7_re" valueReference="66" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-3"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="pole_8_re" valueReference="67" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-4"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="pole_9_re" valueReference="68" description="real part of a closed-loop pole of A_e - B_e K that every method places (section VII)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" max="-2.2250738585072014e-308" start="-5"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="pole_1_im" valueReference="70" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="pole_2_im" valueReference="71" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="pole_3_im" valueReference="72" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="pole_4_im" valueReference="73" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="pole_5_im" valueReference="74" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="-1"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="pole_6_im" valueReference="75" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="1"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="pole_7_im" valueReference="76" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="pole_8_im" valueReference="77" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="pole_9_im" valueReference="78" description="imaginary part of the closed-loop pole of the same number (a complex pole needs its conjugate among the nine)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="V_trim" valueReference="50" description="trim airspeed V0 (deviations are taken from it)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="2.2250738585072014e-308" max="11185.999999999998" start="3026"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="gamma_trim" valueReference="51" description="trim flight-path angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-1.5707963267948963" max="1.5707963267948963" start="0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="h_trim" valueReference="52" description="trim altitude h0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="2.2250738585072014e-308" max="85999.952906242" start="30000"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="alpha_trim" valueReference="53" description="trim rigid angle of attack" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-0.5235987755982987" max="0.5235987755982987" start="0.001434660644838835"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="q_trim" valueReference="54" description="trim pitch rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" min="-6.283185307179585" max="6.283185307179585" start="0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="throttle_trim" valueReference="55" description="trim throttle u0" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" max="1" start="0.06299999999999827"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="elevon_trim" valueReference="56" description="trim rigid elevon u0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-0.3490658503988659" max="0.3490658503988659" start="-0.1376192115199706"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="A0_11" valueReference="100" description="rigid model at the trim: d(dV/dt)/dV" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="-0.00037691675548865133"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="A0_12" valueReference="101" description="rigid model at the trim: d(dV/dt)/dgamma" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s^2/rad" start="-9.72841573120666"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="A0_13" valueReference="102" description="rigid model at the trim: d(dV/dt)/dh" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s^2" start="2.4940731637395285e-6"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="A0_14" valueReference="103" description="rigid model at the trim: d(dV/dt)/dalpha" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s^2/rad" start="4.476636011537528"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="A0_15" valueReference="104" description="rigid model at the trim: d(dV/dt)/dq" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/rad" start="0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="A0_21" valueReference="105" description="rigid model at the trim: d(dgamma/dt)/dV" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="2.1247006183188877e-6"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="A0_22" valueReference="106" description="rigid model at the trim: d(dgamma/dt)/dgamma" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="A0_23" valueReference="107" description="rigid model at the trim: d(dgamma/dt)/dh" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m/s" start="-4.2077744508725777e-7"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="A0_24" valueReference="108" description="rigid model at the trim: d(dgamma/dt)/dalpha" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0.08374040453852771"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="A0_25" valueReference="109" description="rigid model at the trim: d(dgamma/dt)/dq" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="A0_31" valueReference="110" description="rigid model at the trim: d(dh/dt)/dV" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="A0_32" valueReference="111" description="rigid model at the trim: d(dh/dt)/dgamma" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/rad" start="3026"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="A0_33" valueReference="112" description="rigid model at the trim: d(dh/dt)/dh" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="A0_34" valueReference="113" description="rigid model at the trim: d(dh/dt)/dalpha" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/rad" start="0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="A0_35" valueReference="114" description="rigid model at the trim: d(dh/dt)/dq" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/rad" start="0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="A0_41" valueReference="115" description="rigid model at the trim: d(dalpha/dt)/dV" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="-2.1247006183188877e-6"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="A0_42" valueReference="116" description="rigid model at the trim: d(dalpha/dt)/dgamma" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="A0_43" valueReference="117" description="rigid model at the trim: d(dalpha/dt)/dh" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m/s" start="4.2077744508725777e-7"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="A0_44" valueReference="118" description="rigid model at the trim: d(dalpha/dt)/dalpha" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="-0.08374040453852771"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="A0_45" valueReference="119" description="rigid model at the trim: d(dalpha/dt)/dq" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="A0_51" valueReference="120" description="rigid model at the trim: d(dq/dt)/dV" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m/s" start="-6.202809682455509e-6"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="A0_52" valueReference="121" description="rigid model at the trim: d(dq/dt)/dgamma" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s^2" start="0"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="A0_53" valueReference="122" description="rigid model at the trim: d(dq/dt)/dh" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m/s^2" start="4.104423839884801e-8"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="A0_54" valueReference="123" description="rigid model at the trim: d(dq/dt)/dalpha" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s^2" start="7.125711277309137"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="A0_55" valueReference="124" description="rigid model at the trim: d(dq/dt)/dq" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="B0_11" valueReference="200" description="rigid model at the trim: d(dV/dt)/dthrottle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s^2" start="24.052656654079534"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="B0_12" valueReference="201" description="rigid model at the trim: d(dV/dt)/delevon" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s^2/rad" start="11.8664183545276"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="B0_21" valueReference="202" description="rigid model at the trim: d(dgamma/dt)/dthrottle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.000011403642954531955"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="B0_22" valueReference="203" description="rigid model at the trim: d(dgamma/dt)/delevon" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0.01357443712442102"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="B0_31" valueReference="204" description="rigid model at the trim: d(dh/dt)/dthrottle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="B0_32" valueReference="205" description="rigid model at the trim: d(dh/dt)/delevon" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/rad" start="0"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="B0_41" valueReference="206" description="rigid model at the trim: d(dalpha/dt)/dthrottle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="-0.000011403642954531955"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="B0_42" valueReference="207" description="rigid model at the trim: d(dalpha/dt)/delevon" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="-0.01357443712442102"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="B0_51" valueReference="208" description="rigid model at the trim: d(dq/dt)/dthrottle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s^2" start="0.39582759166352427"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="B0_52" valueReference="209" description="rigid model at the trim: d(dq/dt)/delevon" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s^2" start="-2.3258030054933796"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="A_hat_11" valueReference="300" description="identified d(dV/dt)/dV (eq. 32) at the time reached; starts at A0_11" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="A_hat_12" valueReference="301" description="identified d(dV/dt)/dgamma (eq. 32) at the time reached; starts at A0_12" causality="local" variability="discrete">
      <Real unit="m/s^2/rad"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="A_hat_13" valueReference="302" description="identified d(dV/dt)/dh (eq. 32) at the time reached; starts at A0_13" causality="local" variability="discrete">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="A_hat_14" valueReference="303" description="identified d(dV/dt)/dalpha (eq. 32) at the time reached; starts at A0_14" causality="local" variability="discrete">
      <Real unit="m/s^2/rad"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="A_hat_15" valueReference="304" description="identified d(dV/dt)/dq (eq. 32) at the time reached; starts at A0_15" causality="local" variability="discrete">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="A_hat_21" valueReference="305" description="identified d(dgamma/dt)/dV (eq. 32) at the time reached; starts at A0_21" causality="local" variability="discrete">
      <Real unit="rad/m"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="A_hat_22" valueReference="306" description="identified d(dgamma/dt)/dgamma (eq. 32) at the time reached; starts at A0_22" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="A_hat_23" valueReference="307" description="identified d(dgamma/dt)/dh (eq. 32) at the time reached; starts at A0_23" causality="local" variability="discrete">
      <Real unit="rad/m/s"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="A_hat_24" valueReference="308" description="identified d(dgamma/dt)/dalpha (eq. 32) at the time reached; starts at A0_24" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="A_hat_25" valueReference="309" description="identified d(dgamma/dt)/dq (eq. 32) at the time reached; starts at A0_25" causality="local" variability="discrete">
      <Real/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="A_hat_31" valueReference="310" description="identified d(dh/dt)/dV (eq. 32) at the time reached; starts at A0_31" causality="local" variability="discrete">
      <Real/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="A_hat_32" valueReference="311" description="identified d(dh/dt)/dgamma (eq. 32) at the time reached; starts at A0_32" causality="local" variability="discrete">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="A_hat_33" valueReference="312" description="identified d(dh/dt)/dh (eq. 32) at the time reached; starts at A0_33" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="A_hat_34" valueReference="313" description="identified d(dh/dt)/dalpha (eq. 32) at the time reached; starts at A0_34" causality="local" variability="discrete">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="A_hat_35" valueReference="314" description="identified d(dh/dt)/dq (eq. 32) at the time reached; starts at A0_35" causality="local" variability="discrete">
      <Real unit="m/rad"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="A_hat_41" valueReference="315" description="identified d(dalpha/dt)/dV (eq. 32) at the time reached; starts at A0_41" causality="local" variability="discrete">
      <Real unit="rad/m"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="A_hat_42" valueReference="316" description="identified d(dalpha/dt)/dgamma (eq. 32) at the time reached; starts at A0_42" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="A_hat_43" valueReference="317" description="identified d(dalpha/dt)/dh (eq. 32) at the time reached; starts at A0_43" causality="local" variability="discrete">
      <Real unit="rad/m/s"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="A_hat_44" valueReference="318" description="identified d(dalpha/dt)/dalpha (eq. 32) at the time reached; starts at A0_44" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="A_hat_45" valueReference="319" description="identified d(dalpha/dt)/dq (eq. 32) at the time reached; starts at A0_45" causality="local" variability="discrete">
      <Real/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="A_hat_51" valueReference="320" description="identified d(dq/dt)/dV (eq. 32) at the time reached; starts at A0_51" causality="local" variability="discrete">
      <Real unit="rad/m/s"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="A_hat_52" valueReference="321" description="identified d(dq/dt)/dgamma (eq. 32) at the time reached; starts at A0_52" causality="local" variability="discrete">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="A_hat_53" valueReference="322" description="identified d(dq/dt)/dh (eq. 32) at the time reached; starts at A0_53" causality="local" variability="discrete">
      <Real unit="rad/m/s^2"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="A_hat_54" valueReference="323" description="identified d(dq/dt)/dalpha (eq. 32) at the time reached; starts at A0_54" causality="local" variability="discrete">
      <Real unit="1/s^2"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="A_hat_55" valueReference="324" description="identified d(dq/dt)/dq (eq. 32) at the time reached; starts at A0_55" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="B_hat_11" valueReference="400" description="identified d(dV/dt)/dthrottle (eq. 32) at the time reached; starts at B0_11" causality="local" variability="discrete">
      <Real unit="m/s^2"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="B_hat_12" valueReference="401" description="identified d(dV/dt)/delevon (eq. 32) at the time reached; starts at B0_12" causality="local" variability="discrete">
      <Real unit="m/s^2/rad"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="B_hat_21" valueReference="402" description="identified d(dgamma/dt)/dthrottle (eq. 32) at the time reached; starts at B0_21" causality="local" variability="discrete">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="B_hat_22" valueReference="403" description="identified d(dgamma/dt)/delevon (eq. 32) at the time reached; starts at B0_22" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="B_hat_31" valueReference="404" description="identified d(dh/dt)/dthrottle (eq. 32) at the time reached; starts at B0_31" causality="local" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="B_hat_32" valueReference="405" description="identified d(dh/dt)/delevon (eq. 32) at the time reached; starts at B0_32" causality="local" variability="discrete">
      <Real unit="m/s/rad"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="B_hat_41" valueReference="406" description="identified d(dalpha/dt)/dthrottle (eq. 32) at the time reached; starts at B0_41" causality="local" variability="discrete">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="B_hat_42" valueReference="407" description="identified d(dalpha/dt)/delevon (eq. 32) at the time reached; starts at B0_42" causality="local" variability="discrete">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="B_hat_51" valueReference="408" description="identified d(dq/dt)/dthrottle (eq. 32) at the time reached; starts at B0_51" causality="local" variability="discrete">
      <Real unit="rad/s^2"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="B_hat_52" valueReference="409" description="identified d(dq/dt)/delevon (eq. 32) at the time reached; starts at B0_52" causality="local" variability="discrete">
      <Real unit="1/s^2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="13" dependencies="3" dependenciesKind="dependent"/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
