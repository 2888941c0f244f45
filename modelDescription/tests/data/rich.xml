<?xml version="1.0" encoding="UTF-8"?>
<!-- The rich sample of the model_description tests, with vendor annotations, source files and display units added: the seed of the mutation test. -->
<fmiModelDescription
  xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
  fmiVersion="2.0"
  modelName="RichModel"
  guid="{00000000-0000-0000-0000-000000000000}"
  description="Every element kind of FMI 2.0"
  author="A. Author &lt;a@example.org&gt;"
  version="1.2.3"
  copyright="(c) 2024 &amp; later"
  license="MIT OR Apache-2.0"
  generationTool="model_description tests"
  generationDateAndTime="2024-05-01T12:00:00Z"
  variableNamingConvention="structured"
  numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="rich_me">
    <SourceFiles>
      <File name="rich.c"/>
    </SourceFiles>
  </ModelExchange>
  <CoSimulation
    modelIdentifier="rich"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="deg">
      <BaseUnit rad="1" factor="0.017453292519943295"/>
      <DisplayUnit name="rev" factor="0.002777777777777778"/>
    </Unit>
    <Unit name="degC">
      <BaseUnit K="1" offset="273.15"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="bare"/>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="all">
      <BaseUnit kg="1" m="-1" s="2" A="-2" K="3" mol="-3" cd="4" rad="-4" factor="2.5" offset="-1e-9"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Stiffness" description="rotational stiffness">
      <Real quantity="RotationalSpringConstant" unit="N.m/rad" min="0.0" max="1.7976931348623157e308"/>
    </SimpleType>
    <SimpleType name="Count">
      <Integer quantity="Number" min="-2147483648" max="100"/>
    </SimpleType>
    <SimpleType name="Flag">
      <Boolean/>
    </SimpleType>
    <SimpleType name="Label">
      <String/>
    </SimpleType>
    <SimpleType name="Mode" description="operating modes">
      <Enumeration>
        <Item name="off" value="1" description="no torque"/>
        <Item name="position" value="2"/>
        <Item name="impedance" value="3" description="frequency-shaped"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll" description="everything"/>
    <Category name="logError"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" tolerance="1e-6" stepSize="0.001"/>
  <VendorAnnotations>
    <Tool name="Vendor">
      <Settings level="3"><Value x="1">free text &amp; <![CDATA[<raw>]]></Value></Settings>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="k" valueReference="1" description="gain &amp; &quot;stiffness&quot; &lt;N/m&gt;" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Stiffness" unit="N.m/rad" min="0.0" max="1000000.0" nominal="100.0" start="0.15915494309189535"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="u" valueReference="2" causality="input" variability="continuous" canHandleMultipleSetPerTimeInstant="false">
      <Real start="0.001"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="y" valueReference="3" description="tab&#9;here, line&#10;there, cr&#13;" causality="output" variability="continuous" initial="calculated">
      <Real unit="deg"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="n" valueReference="0" causality="output" variability="discrete">
      <Integer declaredType="Count" min="-5" max="2147483647"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="x" valueReference="4" causality="local" variability="continuous" initial="exact">
      <Real start="-0.5"/>
      <Annotations>
        <Tool name="Vendor"><Hint kind="state"/></Tool>
      </Annotations>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="der(x)" valueReference="5" causality="local" variability="continuous">
      <Real derivative="6"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="mode" valueReference="1" description="operating mode" causality="parameter" variability="fixed">
      <Enumeration declaredType="Mode" min="1" max="3" start="2"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="flag" valueReference="0" causality="input" variability="discrete" canHandleMultipleSetPerTimeInstant="true">
      <Boolean declaredType="Flag" start="true"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="tunable" initial="exact">
      <String declaredType="Label" start="a &quot;quoted&quot;&#9;label &amp; &lt;more&gt;&#10;'apostrophe' ünïcödé"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="cp" valueReference="6" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="count" valueReference="1" causality="parameter" variability="tunable">
      <Integer min="0" max="10" start="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="3 6" dependenciesKind="constant dependent"/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="7" dependencies="3 6"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4" dependencies="2 3 6"/>
      <Unknown index="5"/>
      <Unknown index="7" dependencies="3 6"/>
      <Unknown index="11" dependencies="2" dependenciesKind="dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
