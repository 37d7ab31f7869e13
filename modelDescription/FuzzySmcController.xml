<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FuzzySmcController"
  guid="{7c1b5e0a-3d52-4f6e-9a41-2b8f0d6c9e17}"
  description="Takagi-Sugeno fuzzy sliding-mode force command with an adaptive inner loop that turns it into the servo-valve current; docs/model.md. Sampled: u is computed from the inputs at each communication point and held over the step"
  author="active-suspension project"
  version="0.1.0"
  generationTool="hand-written; checked and compiled into the FMU by fmi2-description"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="FuzzySmcController"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="Pa/s"><BaseUnit kg="1" m="-1" s="-3"/></Unit>
    <Unit name="Pa2"><BaseUnit kg="2" m="-2" s="-4"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/m3"><BaseUnit kg="1" m="-2" s="-2"/></Unit>
    <Unit name="N/m5"><BaseUnit kg="1" m="-4" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N.s0.5/m0.5"/>
    <Unit name="N/(m2.5.kg0.5)"/>
    <Unit name="mA"><BaseUnit A="1" factor="0.001"/></Unit>
    <Unit name="m/mA"><BaseUnit m="1" A="-1" factor="1000"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Preset" description="Which controller design is in effect">
      <Enumeration>
        <Item name="tuned" value="1" description="The earlier tuned design: poles -6.28 and -30 +- 51.96j, W = 60 m/s2, boundary layer, paper's equivalent control (eta = 1) cancelling the square-root damper, spool-lag compensation, 20 mA limit; keeps a +-3.1 kN limit cycle at its force limit (docs/controller.md)"/>
        <Item name="paper" value="2" description="The paper's values: c = (1, 6, 8), W = 1, sgn(s), no compensation, no limit"/>
        <Item name="custom" value="3" description="The custom.* parameters (they start at the comfort values)"/>
        <Item name="comfort" value="4" description="The default: poles -2286 and -0.67 +- 14.9j, W = 1435 m/s2, boundary layer phi = 4.353 m/s, no equivalent control (eta = 0), no damper cancellation, spool-lag compensation, 20 mA limit; brings the body to rest"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="SwitchingLaw" description="The switching function sigma(s)">
      <Enumeration>
        <Item name="sign" value="1" description="sgn(s), as in the paper"/>
        <Item name="boundaryLayer" value="2" description="sat(s / phi)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Operating events (status OK): design in effect, design check (sliding-surface poles, an unstable surface, a negative reaching margin), inputs back in range"/>
    <Category name="logStatusWarning" description="Warnings (results to distrust): inputs beyond the plausible range, clamped to it"/>
    <Category name="logStatusDiscard" description="Steps the FMU could not complete"/>
    <Category name="logStatusError" description="Refused calls and failed initialisation"/>
    <Category name="logStatusFatal" description="Unrecoverable faults"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="body.position" valueReference="0" causality="input" variability="continuous" description="x1: body (sprung mass) displacement, from the plant output of the same name; read at each communication point and held over the step">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="wheel.position" valueReference="1" causality="input" variability="continuous" description="x2: wheel (unsprung mass) displacement; read at each communication point and held over the step">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="body.velocity" valueReference="2" causality="input" variability="continuous" description="x3: body velocity; read at each communication point and held over the step">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="wheel.velocity" valueReference="3" causality="input" variability="continuous" description="x4: wheel velocity; read at each communication point and held over the step">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="actuator.pressure" valueReference="4" causality="input" variability="continuous" description="x5: load pressure across the piston, P_p; read at each communication point and held over the step">
      <Real unit="Pa" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="valve.position" valueReference="5" causality="input" variability="continuous" description="x6: spool valve displacement; read at each communication point and held over the step">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="valve.current" valueReference="10" causality="output" variability="continuous" description="u: servo-valve current command, held until the next communication point">
      <Real unit="mA"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="sliding.surface" valueReference="11" causality="output" variability="continuous" description="s = c1 x1 + c2 x2 + c3 x3 + x4">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="sliding.switching" valueReference="12" causality="output" variability="continuous" description="sigma: sgn(s), or sat(s/phi) with the boundary layer">
      <Real /></ScalarVariable>
    <!-- 10 --><ScalarVariable name="force.command" valueReference="13" causality="output" variability="continuous" description="A v_c: actuator force command of the outer loop (after the pressure clip)">
      <Real unit="N"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="pressure.command" valueReference="14" causality="output" variability="continuous" description="v_c: load-pressure command of the outer loop, clipped to +-pressure_command_ratio P_s">
      <Real unit="Pa"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="pressure.command_filtered" valueReference="15" causality="output" variability="continuous" description="v_cf: the command after the first-order command filter (an internal state)">
      <Real unit="Pa"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="pressure.command_rate" valueReference="16" causality="output" variability="continuous" description="d v_cf/dt = omega_f (v_c - v_cf)">
      <Real unit="Pa/s"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="pressure.tracking_error" valueReference="17" causality="output" variability="continuous" description="e = x5 - v_cf: pressure tracking error of the inner loop">
      <Real unit="Pa"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="adaptation.estimate" valueReference="18" causality="output" variability="continuous" description="theta_hat: estimate of the hydraulic scale theta (an internal state, kept within its projection bounds)">
      <Real /></ScalarVariable>
    <!-- 16 --><ScalarVariable name="spool.command" valueReference="19" causality="output" variability="continuous" description="x6_d: spool position the inner loop asks for, clipped to +-x6_max">
      <Real unit="m"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="saturation.pressure_command" valueReference="20" causality="output" variability="discrete" description="true while v_c is clipped">
      <Boolean/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="saturation.spool_command" valueReference="21" causality="output" variability="discrete" description="true while x6_d is clipped">
      <Boolean/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="saturation.current" valueReference="22" causality="output" variability="discrete" description="true while u is clipped to the current limit">
      <Boolean/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="rule[1].weight" valueReference="30" causality="output" variability="continuous" description="lambda_1: normalised weight of rule 1 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 21 --><ScalarVariable name="rule[2].weight" valueReference="31" causality="output" variability="continuous" description="lambda_2: normalised weight of rule 2 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 22 --><ScalarVariable name="rule[3].weight" valueReference="32" causality="output" variability="continuous" description="lambda_3: normalised weight of rule 3 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 23 --><ScalarVariable name="rule[4].weight" valueReference="33" causality="output" variability="continuous" description="lambda_4: normalised weight of rule 4 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 24 --><ScalarVariable name="rule[5].weight" valueReference="34" causality="output" variability="continuous" description="lambda_5: normalised weight of rule 5 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 25 --><ScalarVariable name="rule[6].weight" valueReference="35" causality="output" variability="continuous" description="lambda_6: normalised weight of rule 6 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 26 --><ScalarVariable name="rule[7].weight" valueReference="36" causality="output" variability="continuous" description="lambda_7: normalised weight of rule 7 at the current deflection (0 for rules beyond rules.count)">
      <Real /></ScalarVariable>
    <!-- 27 --><ScalarVariable name="preset" valueReference="100" causality="parameter" variability="fixed" description="Controller design in effect: comfort (4, the default), tuned (1), paper (2, the paper&#x27;s values) or custom (3, the custom.* parameters); docs/controller.md compares them. The values in effect are the design.* calculated parameters">
      <Enumeration declaredType="Preset" start="4"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="custom.surface_c1" valueReference="110" causality="parameter" variability="fixed" description="c1: sliding-surface coefficient of x1 (used when preset = custom; starts at the comfort value)">
      <Real unit="1/s" start="34490"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="custom.surface_c2" valueReference="111" causality="parameter" variability="fixed" description="c2: sliding-surface coefficient of x2 (used when preset = custom; starts at the comfort value)">
      <Real unit="1/s" start="-40294"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="custom.surface_c3" valueReference="112" causality="parameter" variability="fixed" description="c3: sliding-surface coefficient of x3 (x4 has coefficient 1) (used when preset = custom; starts at the comfort value)">
      <Real start="221.25"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="custom.reaching_gain" valueReference="113" causality="parameter" variability="fixed" description="W: switching gain; sliding is reached only if W &gt; K_t h / M_u (used when preset = custom; starts at the comfort value)">
      <Real unit="m/s2" start="1435" min="0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="custom.switching_law" valueReference="114" causality="parameter" variability="fixed" description="sigma(s): sign (the paper) or boundaryLayer, sat(s/phi) (used when preset = custom; starts at the comfort value)">
      <Enumeration declaredType="SwitchingLaw" start="2"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="custom.boundary_layer" valueReference="115" causality="parameter" variability="fixed" description="phi: boundary-layer width of sat(s/phi) (used when preset = custom; starts at the comfort value)">
      <Real unit="m/s" start="4.353" min="0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="custom.cancel_sqrt_damper" valueReference="116" causality="parameter" variability="fixed" description="true: the rule consequents G_i include the square-root damper C_n sqrt(|dv|) sgn(dv) (used when preset = custom; starts at the comfort value)">
      <Boolean start="false"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="custom.compensate_spool_lag" valueReference="117" causality="parameter" variability="fixed" description="true: u = (x6 + tau k6 (x6_d - x6)) / k; false: u = x6_d / k (the paper, spool lag ignored) (used when preset = custom; starts at the comfort value)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="custom.spool_lag_gain" valueReference="118" causality="parameter" variability="fixed" description="k6: bandwidth of the spool-lag compensation (used when preset = custom; starts at the comfort value)">
      <Real unit="1/s" start="400" min="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="custom.limit_current" valueReference="119" causality="parameter" variability="fixed" description="true: |u| &lt;= current_limit (used when preset = custom; starts at the comfort value)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="custom.current_limit" valueReference="120" causality="parameter" variability="fixed" description="u_max: servo-current limit (used when preset = custom; starts at the comfort value)">
      <Real unit="mA" start="20" min="0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="custom.freeze_on_saturation" valueReference="121" causality="parameter" variability="fixed" description="true: theta_hat is frozen over a step whose v_c, x6_d or u saturate (used when preset = custom; starts at the comfort value)">
      <Boolean start="true"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="custom.estimate_min" valueReference="122" causality="parameter" variability="fixed" description="theta_min: lower projection bound of theta_hat (used when preset = custom; starts at the comfort value)">
      <Real start="0.3" min="0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="custom.estimate_max" valueReference="123" causality="parameter" variability="fixed" description="theta_max: upper projection bound of theta_hat (used when preset = custom; starts at the comfort value)">
      <Real start="3" min="0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="design.surface_c1" valueReference="130" causality="calculatedParameter" variability="fixed" initial="calculated" description="c1: sliding-surface coefficient of x1 (in effect, from the preset)">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="design.surface_c2" valueReference="131" causality="calculatedParameter" variability="fixed" initial="calculated" description="c2: sliding-surface coefficient of x2 (in effect, from the preset)">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="design.surface_c3" valueReference="132" causality="calculatedParameter" variability="fixed" initial="calculated" description="c3: sliding-surface coefficient of x3 (x4 has coefficient 1) (in effect, from the preset)">
      <Real/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="design.reaching_gain" valueReference="133" causality="calculatedParameter" variability="fixed" initial="calculated" description="W: switching gain; sliding is reached only if W &gt; K_t h / M_u (in effect, from the preset)">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="design.switching_law" valueReference="134" causality="calculatedParameter" variability="fixed" initial="calculated" description="sigma(s): sign (the paper) or boundaryLayer, sat(s/phi) (in effect, from the preset)">
      <Enumeration declaredType="SwitchingLaw"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="design.boundary_layer" valueReference="135" causality="calculatedParameter" variability="fixed" initial="calculated" description="phi: boundary-layer width of sat(s/phi) (in effect, from the preset)">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="design.cancel_sqrt_damper" valueReference="136" causality="calculatedParameter" variability="fixed" initial="calculated" description="true: the rule consequents G_i include the square-root damper C_n sqrt(|dv|) sgn(dv) (in effect, from the preset)">
      <Boolean/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="design.compensate_spool_lag" valueReference="137" causality="calculatedParameter" variability="fixed" initial="calculated" description="true: u = (x6 + tau k6 (x6_d - x6)) / k; false: u = x6_d / k (the paper, spool lag ignored) (in effect, from the preset)">
      <Boolean/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="design.spool_lag_gain" valueReference="138" causality="calculatedParameter" variability="fixed" initial="calculated" description="k6: bandwidth of the spool-lag compensation (in effect, from the preset)">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="design.limit_current" valueReference="139" causality="calculatedParameter" variability="fixed" initial="calculated" description="true: |u| &lt;= current_limit (in effect, from the preset)">
      <Boolean/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="design.current_limit" valueReference="140" causality="calculatedParameter" variability="fixed" initial="calculated" description="u_max: servo-current limit (in effect, from the preset)">
      <Real unit="mA"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="design.freeze_on_saturation" valueReference="141" causality="calculatedParameter" variability="fixed" initial="calculated" description="true: theta_hat is frozen over a step whose v_c, x6_d or u saturate (in effect, from the preset)">
      <Boolean/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="design.estimate_min" valueReference="142" causality="calculatedParameter" variability="fixed" initial="calculated" description="theta_min: lower projection bound of theta_hat (in effect, from the preset)">
      <Real/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="design.estimate_max" valueReference="143" causality="calculatedParameter" variability="fixed" initial="calculated" description="theta_max: upper projection bound of theta_hat (in effect, from the preset)">
      <Real/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="adaptation.error_decay_rate" valueReference="150" causality="parameter" variability="fixed" description="eps: rate at which the inner loop drives the pressure error e to zero">
      <Real unit="1/s" start="150" min="0"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="adaptation.rho" valueReference="151" causality="parameter" variability="fixed" description="rho: divisor of the adaptation law d theta_hat/dt = e phi_m / rho">
      <Real unit="Pa2" start="100000000000000.0" min="0"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="adaptation.initial_estimate" valueReference="152" causality="parameter" variability="fixed" description="theta_hat(0): initial estimate of the hydraulic scale, within the projection bounds">
      <Real start="0.5" min="0"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="command_filter.bandwidth" valueReference="153" causality="parameter" variability="fixed" description="omega_f: bandwidth of the first-order command filter">
      <Real unit="rad/s" start="300" min="0"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="pressure_command_ratio" valueReference="154" causality="parameter" variability="fixed" description="The pressure command v_c is clipped to +- this fraction of P_s">
      <Real start="0.9" min="0" max="1"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="reaching.road_bound" valueReference="155" causality="parameter" variability="fixed" description="h: bound on |r| for the reaching condition W &gt; K_t h / M_u (default: the paper-bump&#x27;s largest step, 16.3 mm)">
      <Real unit="m" start="0.0163" min="0"/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="command_override.enabled" valueReference="156" causality="parameter" variability="fixed" description="true: the outer loop is bypassed and v_c = command_override.pressure (inner-loop commissioning)">
      <Boolean start="false"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="command_override.pressure" valueReference="157" causality="parameter" variability="fixed" description="v_c used when command_override.enabled">
      <Real unit="Pa" start="0"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="rules.count" valueReference="158" causality="parameter" variability="fixed" description="R: number of fuzzy rules on the deflection, 1..7">
      <Integer start="3" min="1" max="7"/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="rule[1].centre" valueReference="160" causality="parameter" variability="fixed" description="d_1: deflection where rule 1 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="-0.08"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="rule[1].linearisation_deflection" valueReference="161" causality="parameter" variability="fixed" description="Deflection at which rule 1 linearises the spring: K_1 = K_l + 3 K_n d^2">
      <Real unit="m" start="-0.08"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="rule[2].centre" valueReference="162" causality="parameter" variability="fixed" description="d_2: deflection where rule 2 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="rule[2].linearisation_deflection" valueReference="163" causality="parameter" variability="fixed" description="Deflection at which rule 2 linearises the spring: K_2 = K_l + 3 K_n d^2">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="rule[3].centre" valueReference="164" causality="parameter" variability="fixed" description="d_3: deflection where rule 3 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="0.08"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="rule[3].linearisation_deflection" valueReference="165" causality="parameter" variability="fixed" description="Deflection at which rule 3 linearises the spring: K_3 = K_l + 3 K_n d^2">
      <Real unit="m" start="0.08"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="rule[4].centre" valueReference="166" causality="parameter" variability="fixed" description="d_4: deflection where rule 4 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="0.16"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="rule[4].linearisation_deflection" valueReference="167" causality="parameter" variability="fixed" description="Deflection at which rule 4 linearises the spring: K_4 = K_l + 3 K_n d^2">
      <Real unit="m" start="0.16"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="rule[5].centre" valueReference="168" causality="parameter" variability="fixed" description="d_5: deflection where rule 5 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="0.24"/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="rule[5].linearisation_deflection" valueReference="169" causality="parameter" variability="fixed" description="Deflection at which rule 5 linearises the spring: K_5 = K_l + 3 K_n d^2">
      <Real unit="m" start="0.24"/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="rule[6].centre" valueReference="170" causality="parameter" variability="fixed" description="d_6: deflection where rule 6 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="0.32"/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="rule[6].linearisation_deflection" valueReference="171" causality="parameter" variability="fixed" description="Deflection at which rule 6 linearises the spring: K_6 = K_l + 3 K_n d^2">
      <Real unit="m" start="0.32"/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="rule[7].centre" valueReference="172" causality="parameter" variability="fixed" description="d_7: deflection where rule 7 has full membership; the centres of rules 1..R must increase. Rule i&#x27;s membership is 1 at d_i and falls linearly to 0 at its neighbours&#x27; centres (rule 1 is 1 below d_1, rule R is 1 above d_R)">
      <Real unit="m" start="0.4"/></ScalarVariable>
    <!-- 78 --><ScalarVariable name="rule[7].linearisation_deflection" valueReference="173" causality="parameter" variability="fixed" description="Deflection at which rule 7 linearises the spring: K_7 = K_l + 3 K_n d^2">
      <Real unit="m" start="0.4"/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="nominal.sprung_mass" valueReference="200" causality="parameter" variability="fixed" description="M_s: the controller&#x27;s copy of the plant parameter sprung_mass (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="kg" start="443" min="0.001"/></ScalarVariable>
    <!-- 80 --><ScalarVariable name="nominal.unsprung_mass" valueReference="201" causality="parameter" variability="fixed" description="M_u: the controller&#x27;s copy of the plant parameter unsprung_mass (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="kg" start="40" min="0.001"/></ScalarVariable>
    <!-- 81 --><ScalarVariable name="nominal.spring_linear_stiffness" valueReference="202" causality="parameter" variability="fixed" description="K_l: the controller&#x27;s copy of the plant parameter spring_linear_stiffness (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N/m" start="14671" min="0"/></ScalarVariable>
    <!-- 82 --><ScalarVariable name="nominal.spring_cubic_stiffness" valueReference="203" causality="parameter" variability="fixed" description="K_n: the controller&#x27;s copy of the plant parameter spring_cubic_stiffness (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N/m3" start="100000" min="0"/></ScalarVariable>
    <!-- 83 --><ScalarVariable name="nominal.damper_linear_coefficient" valueReference="204" causality="parameter" variability="fixed" description="C_l: the controller&#x27;s copy of the plant parameter damper_linear_coefficient (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N.s/m" start="100" min="0"/></ScalarVariable>
    <!-- 84 --><ScalarVariable name="nominal.damper_asymmetric_coefficient" valueReference="205" causality="parameter" variability="fixed" description="C_s: the controller&#x27;s copy of the plant parameter damper_asymmetric_coefficient (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N.s/m" start="220" min="0"/></ScalarVariable>
    <!-- 85 --><ScalarVariable name="nominal.damper_sqrt_coefficient" valueReference="206" causality="parameter" variability="fixed" description="C_n: the controller&#x27;s copy of the plant parameter damper_sqrt_coefficient (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N.s0.5/m0.5" start="41400" min="0"/></ScalarVariable>
    <!-- 86 --><ScalarVariable name="nominal.tyre_stiffness" valueReference="207" causality="parameter" variability="fixed" description="K_t: the controller&#x27;s copy of the plant parameter tyre_stiffness (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N/m" start="124660" min="0"/></ScalarVariable>
    <!-- 87 --><ScalarVariable name="nominal.piston_area" valueReference="208" causality="parameter" variability="fixed" description="A: the controller&#x27;s copy of the plant parameter piston_area (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="m2" start="3.35e-4" min="1e-12"/></ScalarVariable>
    <!-- 88 --><ScalarVariable name="nominal.hydraulic_stiffness" valueReference="209" causality="parameter" variability="fixed" description="alpha: the controller&#x27;s copy of the plant parameter hydraulic_stiffness (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N/m5" start="4.515e13" min="0"/></ScalarVariable>
    <!-- 89 --><ScalarVariable name="nominal.leakage_coefficient" valueReference="210" causality="parameter" variability="fixed" description="beta: the controller&#x27;s copy of the plant parameter leakage_coefficient (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="1/s" start="1" min="0"/></ScalarVariable>
    <!-- 90 --><ScalarVariable name="nominal.flow_gain" valueReference="211" causality="parameter" variability="fixed" description="gamma: the controller&#x27;s copy of the plant parameter flow_gain (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="N/(m2.5.kg0.5)" start="1.545e9" min="1e-12"/></ScalarVariable>
    <!-- 91 --><ScalarVariable name="nominal.supply_pressure" valueReference="212" causality="parameter" variability="fixed" description="P_s: the controller&#x27;s copy of the plant parameter supply_pressure (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="Pa" start="10342500" min="1"/></ScalarVariable>
    <!-- 92 --><ScalarVariable name="nominal.spool_time_constant" valueReference="213" causality="parameter" variability="fixed" description="tau: the controller&#x27;s copy of the plant parameter spool_time_constant (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="s" start="0.03333333333333333" min="0"/></ScalarVariable>
    <!-- 93 --><ScalarVariable name="nominal.valve_gain" valueReference="214" causality="parameter" variability="fixed" description="k: the controller&#x27;s copy of the plant parameter valve_gain (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="m/mA" start="1e-3" min="1e-12"/></ScalarVariable>
    <!-- 94 --><ScalarVariable name="nominal.spool_limit" valueReference="215" causality="parameter" variability="fixed" description="x6_max: the controller&#x27;s copy of the plant parameter spool_limit (set it apart from the plant&#x27;s to study model mismatch)">
      <Real unit="m" start="0.01" min="0"/></ScalarVariable>
    <!-- 95 --><ScalarVariable name="design.pole[1].real" valueReference="240" causality="calculatedParameter" variability="fixed" initial="calculated" description="Real part of sliding-surface pole 1 (poles ordered by decreasing real part, so pole 1 is the slowest or unstable one)">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 96 --><ScalarVariable name="design.pole[1].imaginary" valueReference="241" causality="calculatedParameter" variability="fixed" initial="calculated" description="Imaginary part of sliding-surface pole 1">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 97 --><ScalarVariable name="design.pole[2].real" valueReference="242" causality="calculatedParameter" variability="fixed" initial="calculated" description="Real part of sliding-surface pole 2">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 98 --><ScalarVariable name="design.pole[2].imaginary" valueReference="243" causality="calculatedParameter" variability="fixed" initial="calculated" description="Imaginary part of sliding-surface pole 2">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 99 --><ScalarVariable name="design.pole[3].real" valueReference="244" causality="calculatedParameter" variability="fixed" initial="calculated" description="Real part of sliding-surface pole 3">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 100 --><ScalarVariable name="design.pole[3].imaginary" valueReference="245" causality="calculatedParameter" variability="fixed" initial="calculated" description="Imaginary part of sliding-surface pole 3">
      <Real unit="1/s"/></ScalarVariable>
    <!-- 101 --><ScalarVariable name="design.required_reaching_gain" valueReference="246" causality="calculatedParameter" variability="fixed" initial="calculated" description="K_t h / M_u: the smallest W that guarantees reaching for |r| &lt;= h">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 102 --><ScalarVariable name="design.reaching_margin" valueReference="247" causality="calculatedParameter" variability="fixed" initial="calculated" description="W - K_t h / M_u: negative means sliding is not guaranteed on this road">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 103 --><ScalarVariable name="design.surface_stable" valueReference="248" causality="calculatedParameter" variability="fixed" initial="calculated" description="true when all three poles of the reduced-order sliding dynamics have negative real parts">
      <Boolean/></ScalarVariable>
    <!-- 104 --><ScalarVariable name="custom.equivalent_control_weight" valueReference="124" causality="parameter" variability="fixed" description="eta: weight of the equivalent-control term c1 x3 + c2 x4 - (K_t/M_u) x2 in the force command, 1 in the paper&#x27;s law, 0 in comfort (used when preset = custom; starts at the comfort value)">
      <Real start="0" min="0" max="1"/></ScalarVariable>
    <!-- 105 --><ScalarVariable name="design.equivalent_control_weight" valueReference="144" causality="calculatedParameter" variability="fixed" initial="calculated" description="eta: weight of the equivalent-control term c1 x3 + c2 x4 - (K_t/M_u) x2 in the force command, 1 in the paper&#x27;s law, 0 in comfort (in effect, from the preset)">
      <Real /></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies="1 2 3 4 5 6"/>
      <Unknown index="8" dependencies="1 2 3 4"/>
      <Unknown index="9" dependencies="1 2 3 4"/>
      <Unknown index="10" dependencies="1 2 3 4"/>
      <Unknown index="11" dependencies="1 2 3 4"/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="1 2 3 4"/>
      <Unknown index="14" dependencies="5"/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies="1 2 3 4 5"/>
      <Unknown index="17" dependencies="1 2 3 4"/>
      <Unknown index="18" dependencies="1 2 3 4 5"/>
      <Unknown index="19" dependencies="1 2 3 4 5 6"/>
      <Unknown index="20" dependencies="1 2"/>
      <Unknown index="21" dependencies="1 2"/>
      <Unknown index="22" dependencies="1 2"/>
      <Unknown index="23" dependencies="1 2"/>
      <Unknown index="24" dependencies="1 2"/>
      <Unknown index="25" dependencies="1 2"/>
      <Unknown index="26" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="1 2 3 4 5 6 27 28 29 30 31 32 33 34 35 36 37 38 56 58 59 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 104"/>
      <Unknown index="8" dependencies="1 2 3 4 27 28 29 30"/>
      <Unknown index="9" dependencies="1 2 3 4 27 28 29 30 32 33"/>
      <Unknown index="10" dependencies="1 2 3 4 27 28 29 30 31 32 33 34 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 91 104"/>
      <Unknown index="11" dependencies="1 2 3 4 27 28 29 30 31 32 33 34 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 91 104"/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="1 2 3 4 27 28 29 30 31 32 33 34 59 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 91 104"/>
      <Unknown index="14" dependencies="5"/>
      <Unknown index="15" dependencies="58"/>
      <Unknown index="16" dependencies="1 2 3 4 5 27 28 29 30 31 32 33 34 56 58 59 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 94 104"/>
      <Unknown index="17" dependencies="1 2 3 4 27 28 29 30 31 32 33 34 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 91 104"/>
      <Unknown index="18" dependencies="1 2 3 4 5 27 28 29 30 31 32 33 34 56 58 59 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 94 104"/>
      <Unknown index="19" dependencies="1 2 3 4 5 6 27 28 29 30 31 32 33 34 35 36 37 38 56 58 59 60 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 104"/>
      <Unknown index="20" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="21" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="22" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="23" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="24" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="25" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="26" dependencies="1 2 64 65 67 69 71 73 75 77"/>
      <Unknown index="42" dependencies="27 28"/>
      <Unknown index="43" dependencies="27 29"/>
      <Unknown index="44" dependencies="27 30"/>
      <Unknown index="45" dependencies="27 31"/>
      <Unknown index="46" dependencies="27 32"/>
      <Unknown index="47" dependencies="27 33"/>
      <Unknown index="48" dependencies="27 34"/>
      <Unknown index="49" dependencies="27 35"/>
      <Unknown index="50" dependencies="27 36"/>
      <Unknown index="51" dependencies="27 37"/>
      <Unknown index="52" dependencies="27 38"/>
      <Unknown index="53" dependencies="27 39"/>
      <Unknown index="54" dependencies="27 40"/>
      <Unknown index="55" dependencies="27 41"/>
      <Unknown index="95" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="96" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="97" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="98" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="99" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="100" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="101" dependencies="61 80 86"/>
      <Unknown index="102" dependencies="27 31 61 80 86"/>
      <Unknown index="103" dependencies="27 28 29 30 79 80 86"/>
      <Unknown index="105" dependencies="27 104"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
