<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Lag" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
    description="first-order lag y' = (u - y)/tau" author="ghv-fmi system tests" generationTool="hand"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Lag" canHandleVariableCommunicationStepSize="true"
      canNotUseMemoryManagementFunctions="false"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <VendorAnnotations>
    <Tool name="ghv-tests"><Anything goes="here"/></Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="tau" valueReference="2" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="y0" valueReference="3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="4" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="end_at" valueReference="5" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1" unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/></Outputs>
    <InitialUnknowns><Unknown index="2"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
