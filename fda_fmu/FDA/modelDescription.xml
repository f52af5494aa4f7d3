<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FDA"
  description="Fluid Dynamic Absorber (FDA) between a car-body point and a bogie-frame point: fluid inertia (M_f), quadratic pressure loss C_q v|v| and the plunger spring k_pi; plunger integrated inside. All positions are absolute vertical, z up; forces are the forces ON the car body and ON the bogie frame, positive up. Gravity on fluid and plunger is neglected (no preload)."
  author="ngt_fullcar"
  version="1.2"
  license="BSD-3-Clause"
  generationTool="ngt_fullcar fda_fmu (hand-written C99, own FMI 2.0 glue)"
  guid="{bb5143f2-8881-4aaf-aa88-ff4f068c1844}"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="FDA"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation
    modelIdentifier="FDA"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="fmi2_glue.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="s/m"><BaseUnit m="-1" s="1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s2/m2"><BaseUnit kg="1" m="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors (always reported, also with logging off)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logEvents" description="Instantiation, initialization, reset"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" tolerance="1e-8" stepSize="1e-3"/>

  <ModelVariables>
    <!-- 1 --> <ScalarVariable name="alpha" valueReference="0" causality="parameter" variability="fixed" initial="exact"
      description="area ratio A/a of wide to narrow section, &gt; 1"><Real unit="1" start="50"/></ScalarVariable>
    <!-- 2 --> <ScalarVariable name="R" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="radius of the wide section, A = pi R^2, &gt; 0"><Real unit="m" start="0.071"/></ScalarVariable>
    <!-- 3 --> <ScalarVariable name="stroke" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="stroke length S = 2 L + l, &gt; 0"><Real unit="m" start="0.37"/></ScalarVariable>
    <!-- 4 --> <ScalarVariable name="beta" valueReference="3" causality="parameter" variability="fixed" initial="exact"
      description="length ratio L/l of wide to narrow section, &gt; 0"><Real unit="1" start="0.72"/></ScalarVariable>
    <!-- 5 --> <ScalarVariable name="rho" valueReference="4" causality="parameter" variability="fixed" initial="exact"
      description="fluid density, &gt; 0"><Real unit="kg/m3" start="880"/></ScalarVariable>
    <!-- 6 --> <ScalarVariable name="m_pi" valueReference="5" causality="parameter" variability="fixed" initial="exact"
      description="plunger mass, &gt;= 0"><Real unit="kg" start="0.2"/></ScalarVariable>
    <!-- 7 --> <ScalarVariable name="k_pi" valueReference="6" causality="parameter" variability="fixed" initial="exact"
      description="plunger spring between plunger and bogie-frame point, &gt; 0"><Real unit="N/m" start="40000"/></ScalarVariable>
    <!-- 8 --> <ScalarVariable name="atf" valueReference="7" causality="parameter" variability="fixed" initial="exact"
      description="smoothing factor of sign_mode 1: sign(v) ~ (2/pi) atan(atf v), &gt; 0"><Real unit="s/m" start="1000"/></ScalarVariable>
    <!-- 9 --> <ScalarVariable name="internal_step" valueReference="8" causality="parameter" variability="fixed" initial="exact"
      description="co-simulation: largest RK4 substep; doStep uses ceil(h/internal_step) equal substeps, &gt; 0"><Real unit="s" start="1e-4"/></ScalarVariable>
    <!-- 10 --> <ScalarVariable name="sign_mode" valueReference="9" causality="parameter" variability="fixed" initial="exact"
      description="sign in F_d = C_q v^2 sign(v): 0 exact, 1 (2/pi) atan(atf v) (the study's smoothing)"><Integer start="0" min="0" max="1"/></ScalarVariable>

    <!-- 11 --> <ScalarVariable name="car_pos_in" valueReference="10" causality="input" variability="continuous"
      description="z_c: absolute vertical position of the car-body attachment point (FDA frame), z up"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 12 --> <ScalarVariable name="carvel_in" valueReference="11" causality="input" variability="continuous"
      description="z_c': absolute vertical velocity of the car-body point, z up"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 13 --> <ScalarVariable name="caracc_in" valueReference="12" causality="input" variability="continuous"
      description="z_c'': absolute vertical acceleration of the car-body point, z up (the fluid inertia acts on it)"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 14 --> <ScalarVariable name="frame_pos_in" valueReference="13" causality="input" variability="continuous"
      description="z_b: absolute vertical position of the bogie-frame attachment point (plunger spring end), z up"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 15 --> <ScalarVariable name="framevel_in" valueReference="14" causality="input" variability="continuous"
      description="z_b': absolute vertical velocity of the bogie-frame point, z up"><Real unit="m/s" start="0"/></ScalarVariable>

    <!-- 16 --> <ScalarVariable name="carforce_out" valueReference="20" causality="output" variability="continuous" initial="calculated"
      description="vertical force ON the car body at its attachment point, positive up: -(M11 z_c'' + M12 z_pi'') + C_q v|v|, v = z_pi' - z_c'"><Real unit="N"/></ScalarVariable>
    <!-- 17 --> <ScalarVariable name="frameforce_out" valueReference="21" causality="output" variability="continuous" initial="calculated"
      description="vertical force ON the bogie frame at its attachment point, positive up: k_pi (z_pi - z_b)"><Real unit="N"/></ScalarVariable>
    <!-- 18 --> <ScalarVariable name="plunger_pos_out" valueReference="22" causality="output" variability="continuous" initial="calculated"
      description="z_pi: absolute vertical plunger position, z up"><Real unit="m"/></ScalarVariable>
    <!-- 19 --> <ScalarVariable name="s_rel_out" valueReference="23" causality="output" variability="continuous" initial="calculated"
      description="relative displacement s_rel = z_pi - z_c of plunger in the FDA frame (compare with the stroke)"><Real unit="m"/></ScalarVariable>
    <!-- 20 --> <ScalarVariable name="dp_out" valueReference="24" causality="output" variability="continuous" initial="calculated"
      description="pressure loss dp = F_d / A = 1/2 rho sum_zeta alpha^2 v|v|, v = z_pi' - z_c'"><Real unit="Pa"/></ScalarVariable>

    <!-- 21 --> <ScalarVariable name="z_pi" valueReference="30" causality="local" variability="continuous" initial="exact"
      description="state: absolute vertical plunger position, z up (set before initialization; 0 = spring relaxed for z_b = 0)"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 22 --> <ScalarVariable name="der(z_pi)" valueReference="31" causality="local" variability="continuous" initial="calculated"
      description="derivative of z_pi"><Real unit="m/s" derivative="21"/></ScalarVariable>
    <!-- 23 --> <ScalarVariable name="v_pi" valueReference="32" causality="local" variability="continuous" initial="exact"
      description="state: absolute vertical plunger velocity, z up"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 24 --> <ScalarVariable name="der(v_pi)" valueReference="33" causality="local" variability="continuous" initial="calculated"
      description="plunger acceleration: (-M12 z_c'' - C_q v|v| - k_pi (z_pi - z_b)) / (m_pi + M22)"><Real unit="m/s2" derivative="23"/></ScalarVariable>

    <!-- 25 --> <ScalarVariable name="m_F" valueReference="40" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="fluid mass in the narrow section, rho (A/alpha) S/(1 + 2 beta)"><Real unit="kg"/></ScalarVariable>
    <!-- 26 --> <ScalarVariable name="C_q" valueReference="41" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="quadratic damping constant 1/2 rho alpha^2 (0.44 + (1 - 1/alpha)^2) A"><Real unit="N.s2/m2"/></ScalarVariable>
    <!-- 27 --> <ScalarVariable name="m_eff" valueReference="42" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="plunger effective mass m_pi + m_F (alpha^2 + 2 alpha beta)"><Real unit="kg"/></ScalarVariable>
    <!-- 28 --> <ScalarVariable name="orifice_d" valueReference="50" causality="parameter" variability="fixed" initial="exact"
      description="orifice variant: orifice diameter d_o in the narrow channel, 0 = no orifice, else (0, 2 sqrt(a/pi)]"><Real unit="m" start="0"/></ScalarVariable>
    <!-- 29 --> <ScalarVariable name="orifice_t" valueReference="51" causality="parameter" variability="fixed" initial="exact"
      description="orifice plate thickness t_o; adds t_o (a/a_o - 1) to the inertia length of the channel, &gt;= 0, &lt; l"><Real unit="m" start="0.002"/></ScalarVariable>
    <!-- 30 --> <ScalarVariable name="c_d" valueReference="52" causality="parameter" variability="fixed" initial="exact"
      description="orifice discharge coefficient; loss K_o = (a/(c_d a_o) - 1)^2 at the channel velocity, (0, 1]"><Real unit="1" start="0.61"/></ScalarVariable>
    <!-- 31 --> <ScalarVariable name="alpha_min" valueReference="53" causality="parameter" variability="fixed" initial="exact"
      description="controlled cross-section: smallest area ratio, 1 &lt; alpha_min &lt;= alpha_max"><Real unit="1" start="10"/></ScalarVariable>
    <!-- 32 --> <ScalarVariable name="alpha_max" valueReference="54" causality="parameter" variability="fixed" initial="exact"
      description="controlled cross-section: largest area ratio"><Real unit="1" start="200"/></ScalarVariable>
    <!-- 33 --> <ScalarVariable name="actuator_hz" valueReference="55" causality="parameter" variability="fixed" initial="exact"
      description="cross-section actuator: first-order bandwidth, &gt; 0"><Real unit="Hz" start="10"/></ScalarVariable>
    <!-- 34 --> <ScalarVariable name="alpha_rate" valueReference="56" causality="parameter" variability="fixed" initial="exact"
      description="cross-section actuator: rate limit of d(alpha)/dt, &gt; 0"><Real unit="1/s" start="1000"/></ScalarVariable>
    <!-- 35 --> <ScalarVariable name="adaptive_tau" valueReference="57" causality="parameter" variability="fixed" initial="exact"
      description="adaptive controller: time constant of the running mean square of the stroke, &gt; 0"><Real unit="s" start="1"/></ScalarVariable>
    <!-- 36 --> <ScalarVariable name="adaptive_x0" valueReference="58" causality="parameter" variability="fixed" initial="exact"
      description="adaptive controller: stroke amplitude X at which alpha_cmd = alpha, &gt; 0"><Real unit="m" start="0.002"/></ScalarVariable>
    <!-- 37 --> <ScalarVariable name="adaptive_gain" valueReference="59" causality="parameter" variability="fixed" initial="exact"
      description="adaptive controller: alpha_cmd = alpha (1 + g (X/x0 - 1)), gain g in [-4, 4]"><Real unit="1" start="1"/></ScalarVariable>
    <!-- 38 --> <ScalarVariable name="controller" valueReference="60" causality="parameter" variability="fixed" initial="exact"
      description="cross-section controller, sampled once per doStep (co-simulation only): 0 passive (alpha fixed), 1 on-off skyhook, 2 stroke-adaptive, 3 external (alpha_cmd_in), 4 scheduled on the wavelength content"><Integer start="0" min="0" max="4"/></ScalarVariable>
    <!-- 39 --> <ScalarVariable name="alpha_cmd_in" valueReference="15" causality="input" variability="continuous"
      description="alpha command of controller 3, clipped to [alpha_min, alpha_max]"><Real unit="1" start="50"/></ScalarVariable>
    <!-- 40 --> <ScalarVariable name="alpha_out" valueReference="25" causality="output" variability="continuous" initial="calculated"
      description="area ratio now (the design alpha unless a controller moves it)"><Real unit="1"/></ScalarVariable>
    <!-- 41 --> <ScalarVariable name="actuator_power_out" valueReference="26" causality="output" variability="continuous" initial="calculated"
      description="power the cross-section actuator puts into the fluid, -1/2 alpha' (rho A l) (v_rel^2 - v_c^2/alpha^2)"><Real unit="W"/></ScalarVariable>
    <!-- 42 --> <ScalarVariable name="sched_window" valueReference="61" causality="parameter" variability="fixed" initial="exact"
      description="scheduled controller: window (time constant) of the running energies, in [0.2, 60]"><Real unit="s" start="3"/></ScalarVariable>
    <!-- 43 --> <ScalarVariable name="sched_split_hz" valueReference="62" causality="parameter" variability="fixed" initial="exact"
      description="scheduled controller: first-order low-pass splitting low from high stroke-rate content, in [0.3, 10]"><Real unit="Hz" start="2"/></ScalarVariable>
    <!-- 44 --> <ScalarVariable name="sched_threshold" valueReference="63" causality="parameter" variability="fixed" initial="exact"
      description="scheduled controller: low-frequency share of the stroke-rate energy above which alpha goes to alpha_high, in [0, 1]"><Real unit="1" start="0.5"/></ScalarVariable>
    <!-- 45 --> <ScalarVariable name="sched_hysteresis" valueReference="64" causality="parameter" variability="fixed" initial="exact"
      description="scheduled controller: width of the switching band around the threshold, in [0, 0.5]"><Real unit="1" start="0.1"/></ScalarVariable>
    <!-- 46 --> <ScalarVariable name="alpha_low" valueReference="65" causality="parameter" variability="fixed" initial="exact"
      description="scheduled controller: alpha of the short-wave regime, in [alpha_min, alpha_high]"><Real unit="1" start="11.8"/></ScalarVariable>
    <!-- 47 --> <ScalarVariable name="alpha_high" valueReference="66" causality="parameter" variability="fixed" initial="exact"
      description="scheduled controller: alpha of the long-wave regime, in [alpha_low, alpha_max]"><Real unit="1" start="199"/></ScalarVariable>
    <!-- 48 --> <ScalarVariable name="low_share_out" valueReference="67" causality="output" variability="continuous" initial="calculated"
      description="scheduled controller: its estimate, the low-frequency share of the stroke-rate energy"><Real unit="1"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="16" dependencies="12 13 14 21 23" dependenciesKind="dependent fixed fixed fixed dependent"/>
      <Unknown index="17" dependencies="14 21" dependenciesKind="fixed fixed"/>
      <Unknown index="18" dependencies="21" dependenciesKind="constant"/>
      <Unknown index="19" dependencies="11 21" dependenciesKind="constant constant"/>
      <Unknown index="20" dependencies="12 23" dependenciesKind="dependent dependent"/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies="12 23" dependenciesKind="dependent dependent"/>
      <Unknown index="48" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="22" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="24" dependencies="12 13 14 21 23" dependenciesKind="dependent fixed fixed fixed dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="16"/>
      <Unknown index="17" dependencies="7 14 21"/>
      <Unknown index="18" dependencies="21"/>
      <Unknown index="19" dependencies="11 21"/>
      <Unknown index="20"/>
      <Unknown index="22" dependencies="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6"/>
      <Unknown index="40" dependencies="1"/>
      <Unknown index="41"/>
      <Unknown index="48"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
