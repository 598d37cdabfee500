<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="crash_fmu" guid="{c7a5b0de-0000-4000-8000-00000000dead}"
  description="Test fixture: y = u, then it dies in doStep at crash_time" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="crash_fmu" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="crash_time" valueReference="0" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="1e300"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="exact"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="0: segfault, 1: abort"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
