<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="GearboxNVH" guid="{e5275483-01c8-1a14-3520-f3ab0de73799}" description="Seed paper benchmark (section 9, table 10): pinion, gear, housing seat and radiating panel on the line of action." author="GearboxNVH" version="0.1.0" license="MIT OR Apache-2.0" generationTool="GearboxNVH 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="GearboxNVH" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rpm">
      <BaseUnit s="-1" rad="1" factor="0.10471975511965977"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="1"/>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="dB"/>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="RotationalSpeed">
      <Real quantity="RotationalSpeed" unit="rpm"/>
    </SimpleType>
    <SimpleType name="Force">
      <Real quantity="Force" unit="N"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m"/>
    </SimpleType>
    <SimpleType name="TranslationalStiffness">
      <Real quantity="TranslationalStiffness" unit="N/m"/>
    </SimpleType>
    <SimpleType name="Ratio">
      <Real quantity="Ratio" unit="1"/>
    </SimpleType>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
    <SimpleType name="Frequency">
      <Real quantity="Frequency" unit="Hz"/>
    </SimpleType>
    <SimpleType name="Mass">
      <Real quantity="Mass" unit="kg"/>
    </SimpleType>
    <SimpleType name="InverseTime">
      <Real quantity="InverseTime" unit="1/s"/>
    </SimpleType>
    <SimpleType name="TranslationalDamping">
      <Real quantity="TranslationalDamping" unit="N.s/m"/>
    </SimpleType>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad"/>
    </SimpleType>
    <SimpleType name="Density">
      <Real quantity="Density" unit="kg/m3"/>
    </SimpleType>
    <SimpleType name="Velocity">
      <Real quantity="Velocity" unit="m/s"/>
    </SimpleType>
    <SimpleType name="Area">
      <Real quantity="Area" unit="m2"/>
    </SimpleType>
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
    <SimpleType name="Pressure">
      <Real quantity="Pressure" unit="Pa"/>
    </SimpleType>
    <SimpleType name="SoundPressureLevel">
      <Real quantity="SoundPressureLevel" unit="dB"/>
    </SimpleType>
    <SimpleType name="Energy">
      <Real quantity="Energy" unit="J"/>
    </SimpleType>
    <SimpleType name="ContactState" description="1 drive flank, 0 free flight, -1 back flank">
      <Integer min="-1" max="1"/>
    </SimpleType>
    <SimpleType name="EventCount" description="number of contact changes">
      <Integer min="0"/>
    </SimpleType>
    <SimpleType name="SolverMethod" description="0 explicit Runge-Kutta pair, 1 A-stable implicit method, 2 exponential integrator">
      <Integer min="0" max="2"/>
    </SimpleType>
    <SimpleType name="ExcitationSource" description="-1 automatic, 0 Fourier series, 1 descriptor table, 2 streamed inputs">
      <Integer min="-1" max="2"/>
    </SimpleType>
    <SimpleType name="StiffnessSource" description="0 internal mesh stiffness, 1 the streamed input km_ext">
      <Integer min="0" max="1"/>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="contact events (mesh flank changes) found during a communication step"/>
    <Category name="logStatusWarning" description="messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="messages of calls that return fmi2Discard (solver failure in fmi2DoStep)"/>
    <Category name="logStatusError" description="messages of calls that return fmi2Error (always reported)"/>
    <Category name="logStatusFatal" description="messages of calls that return fmi2Fatal (always reported)"/>
    <Category name="logCalls" description="every call of the FMI API with its arguments"/>
    <Category name="logAll" description="all of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.2" tolerance="1e-8" stepSize="1e-5"/>
  <ModelVariables>
    <ScalarVariable name="op_speed" valueReference="1" description="input shaft (pinion) speed" causality="input" variability="continuous">
      <Real declaredType="RotationalSpeed" unit="rpm" start="3000.0"/>
    </ScalarVariable>
    <ScalarVariable name="op_mesh_load" valueReference="2" description="static mesh force F0 along the line of action" causality="input" variability="continuous">
      <Real declaredType="Force" unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_te_ext" valueReference="3" description="transmission error streamed by the master" causality="input" variability="continuous">
      <Real declaredType="Length" unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_km_ext" valueReference="4" description="mesh stiffness streamed by the master" causality="input" variability="continuous">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="1.2e9"/>
    </ScalarVariable>
    <ScalarVariable name="sol_method" valueReference="5" description="transient method: 0 explicit DOP853, 1 implicit TR-BDF2, 2 exponential (linear models)" causality="parameter" variability="fixed" initial="exact">
      <Integer declaredType="SolverMethod" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="sol_rtol" valueReference="6" description="relative tolerance of the transient solver" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Ratio" unit="1" start="1e-8"/>
    </ScalarVariable>
    <ScalarVariable name="sol_atol" valueReference="7" description="absolute tolerance of the transient solver" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="1e-14"/>
    </ScalarVariable>
    <ScalarVariable name="sol_max_step" valueReference="8" description="largest internal step of the transient solver" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" unit="s" start="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="sol_modal_cutoff" valueReference="9" description="modal coordinates: cut-off of the transient&apos;s reduced basis (the linearized model&apos;s modes below it and the static corrections of every loaded direction); 0 integrates the model&apos;s own coordinates" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Frequency" unit="Hz" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_pinion_mass" valueReference="10" description="mass of coordinate gr_pinion" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="gr_gear_mass" valueReference="11" description="mass of coordinate gr_gear" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="2.4"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_seat_mass" valueReference="12" description="mass of coordinate hsg_seat" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="12.0"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_panel_mass" valueReference="13" description="mass of coordinate hsg_panel" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="25.0"/>
    </ScalarVariable>
    <ScalarVariable name="brg_k1" valueReference="14" description="stiffness between gr_pinion and ground" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="3e8"/>
    </ScalarVariable>
    <ScalarVariable name="brg_k23" valueReference="15" description="stiffness between gr_gear and hsg_seat" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="2e8"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_k34" valueReference="16" description="stiffness between hsg_seat and hsg_panel" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="4e8"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_k4" valueReference="17" description="stiffness between hsg_panel and ground" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="1.5e8"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_alpha" valueReference="18" description="Rayleigh mass-proportional damping" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseTime" unit="1/s" start="84.97"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_beta" valueReference="19" description="Rayleigh stiffness-proportional damping" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" unit="s" start="2.864e-6"/>
    </ScalarVariable>
    <ScalarVariable name="gr_k_mean" valueReference="20" description="mean mesh stiffness k_bar" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="1.2e9"/>
    </ScalarVariable>
    <ScalarVariable name="gr_km_source" valueReference="21" description="mesh stiffness source in the transient: 0 internal, 1 the streamed input km_ext" causality="parameter" variability="fixed" initial="exact">
      <Integer declaredType="StiffnessSource" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_c_mesh" valueReference="22" description="mesh damping c_m" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalDamping" unit="N.s/m" start="3436.8"/>
    </ScalarVariable>
    <ScalarVariable name="gr_backlash" valueReference="23" description="total backlash b" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_force_amp" valueReference="24" description="equivalent harmonic mesh force (peak)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Force" unit="N" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_te_mean" valueReference="25" description="mean transmission error e0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_te_amp[1]" valueReference="26" description="TE amplitude, mesh harmonic 1" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_te_phase[1]" valueReference="27" description="TE phase, mesh harmonic 1" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_km_rel[1]" valueReference="28" description="relative mesh-stiffness amplitude, harmonic 1" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Ratio" unit="1" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_km_phase[1]" valueReference="29" description="mesh-stiffness phase, harmonic 1" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ac_rho" valueReference="30" description="density of the acoustic medium" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Density" unit="kg/m3" start="1.21"/>
    </ScalarVariable>
    <ScalarVariable name="ac_c" valueReference="31" description="speed of sound" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Velocity" unit="m/s" start="343.0"/>
    </ScalarVariable>
    <ScalarVariable name="ac_panel_area" valueReference="32" description="radiating area driven by hsg_panel" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Area" unit="m2" start="0.08"/>
    </ScalarVariable>
    <ScalarVariable name="ac_mic_distance" valueReference="33" description="distance of receiver ac_mic from the radiators" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="gr_pinion_u" valueReference="34" description="displacement of gr_pinion" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gr_pinion_v" valueReference="35" description="velocity of gr_pinion" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="gr_pinion_a" valueReference="36" description="acceleration of gr_pinion" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="gr_gear_u" valueReference="37" description="displacement of gr_gear" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gr_gear_v" valueReference="38" description="velocity of gr_gear" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="gr_gear_a" valueReference="39" description="acceleration of gr_gear" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_seat_u" valueReference="40" description="displacement of hsg_seat" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_seat_v" valueReference="41" description="velocity of hsg_seat" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_seat_a" valueReference="42" description="acceleration of hsg_seat" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_panel_u" valueReference="43" description="displacement of hsg_panel" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_panel_v" valueReference="44" description="velocity of hsg_panel" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="hsg_panel_a" valueReference="45" description="acceleration of hsg_panel" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="gr_dte" valueReference="46" description="mesh compression delta (dynamic transmission error)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gr_x_rel" valueReference="47" description="relative mesh displacement x = delta - e" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gr_mesh_force" valueReference="48" description="mesh force F_m" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gr_contact" valueReference="49" description="1 drive flank, 0 free flight, -1 back flank" causality="output" variability="discrete" initial="calculated">
      <Integer declaredType="ContactState"/>
    </ScalarVariable>
    <ScalarVariable name="gr_contact_events" valueReference="50" description="contact changes since the start" causality="output" variability="discrete" initial="calculated">
      <Integer declaredType="EventCount"/>
    </ScalarVariable>
    <ScalarVariable name="ac_p" valueReference="51" description="pressure at receiver ac_mic" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Pressure" unit="Pa"/>
    </ScalarVariable>
    <ScalarVariable name="ac_spl_fast" valueReference="52" description="receiver level, exponential fast weighting (0.125 s)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="SoundPressureLevel" unit="dB"/>
    </ScalarVariable>
    <ScalarVariable name="ac_spl_steady" valueReference="53" description="receiver level over the latest window of whole mesh periods" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="SoundPressureLevel" unit="dB"/>
    </ScalarVariable>
    <ScalarVariable name="sol_energy" valueReference="54" description="mechanical energy E" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_work_ext" valueReference="55" description="work of the external forces and torques" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_work_param" valueReference="56" description="parametric work of the varying mesh stiffness (1/2 k_m&apos; g^2)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_work_te" valueReference="57" description="work of the transmission-error excitation (-k_m g e&apos;)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_diss_struct" valueReference="58" description="energy dissipated by structural damping" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_diss_mesh" valueReference="59" description="energy dissipated by mesh damping" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_energy_residual" valueReference="60" description="energy balance residual (docs/model.md section 2)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sol_static_residual" valueReference="61" description="largest unbalanced force of the static operating point the run started from, relative to the largest applied load" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Ratio" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="sol_modal_truncation" valueReference="62" description="modal coordinates: largest change of a loaded direction&apos;s receptance below half the cut-off when the basis is enriched, relative to its largest value (0 in the model&apos;s own coordinates)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Ratio" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="gr_excitation_source" valueReference="63" description="source of the mesh excitation: -1 automatic (the descriptor table when one is present, else Fourier), 0 the Fourier series of the model file, 1 the descriptor table, 2 streamed through the inputs te_ext and km_ext" causality="parameter" variability="fixed" initial="exact">
      <Integer declaredType="ExcitationSource" start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="gr_excitation_file" valueReference="64" description="excitation descriptor (JSON or CSV) read at initialization; a relative path is resolved against the FMU&apos;s resources directory; empty: the descriptor packaged in resources/ (if any)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
