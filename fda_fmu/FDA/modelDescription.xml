<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FDA"
  description="Fluid Dynamic Absorber (FDA) between a car-body point and a bogie-frame point: fluid inertia (M_f), quadratic pressure loss C_q v|v| and the plunger spring k_pi; plunger integrated inside. All positions are absolute vertical, z up; forces are the forces ON the car body and ON the bogie frame, positive up. Gravity on fluid and plunger is neglected (no preload)."
  author="ngt_fullcar"
  version="1.0"
  license="BSD-3-Clause"
  generationTool="ngt_fullcar fda_fmu (hand-written C99, own FMI 2.0 glue)"
  guid="{16cfa4be-34b5-4f21-8d12-28d900510314}"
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
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="16" dependencies="12 13 14 21 23" dependenciesKind="dependent fixed fixed fixed dependent"/>
      <Unknown index="17" dependencies="14 21" dependenciesKind="fixed fixed"/>
      <Unknown index="18" dependencies="21" dependenciesKind="constant"/>
      <Unknown index="19" dependencies="11 21" dependenciesKind="constant constant"/>
      <Unknown index="20" dependencies="12 23" dependenciesKind="dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="22" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="24" dependencies="12 13 14 21 23" dependenciesKind="dependent fixed fixed fixed dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="16" dependencies="1 2 3 4 5 6 7 8 10 12 13 14 21 23"/>
      <Unknown index="17" dependencies="7 14 21"/>
      <Unknown index="18" dependencies="21"/>
      <Unknown index="19" dependencies="11 21"/>
      <Unknown index="20" dependencies="1 5 8 10 12 23"/>
      <Unknown index="22" dependencies="23"/>
      <Unknown index="24" dependencies="1 2 3 4 5 6 7 8 10 12 13 14 21 23"/>
      <Unknown index="25" dependencies="1 2 3 4 5"/>
      <Unknown index="26" dependencies="1 2 5"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
