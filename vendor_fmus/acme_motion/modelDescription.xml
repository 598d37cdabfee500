<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ACME MC-200 motion controller"
  guid="{8a6f1e52-3c0b-4d7e-9a61-acme0mc200f1}" generationTool="gcc (hand-written C)"
  description="Elevator motion controller: S-curve, speed PI with feed-forward, levelling, brake sequence"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="acme_motion" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="mm/s"><BaseUnit m="1" s="-1" factor="0.001"/></Unit>
    <Unit name="mm/s2"><BaseUnit m="1" s="-2" factor="0.001"/></Unit>
    <Unit name="mm/s3"><BaseUnit m="1" s="-3" factor="0.001"/></Unit>
    <Unit name="rpm"><BaseUnit rad="1" s="-1" factor="0.10471975511965977"/></Unit>
    <Unit name="%"><BaseUnit factor="0.01"/></Unit>
    <Unit name="%/m"><BaseUnit m="-1" factor="0.01"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="25" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="CallTime" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="time of the floor call"><Real unit="s" start="0.5"/></ScalarVariable>
    <ScalarVariable name="VNom" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="rated speed"><Real unit="mm/s" start="1000"/></ScalarVariable>
    <ScalarVariable name="ANom" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="rated acceleration"><Real unit="mm/s2" start="500"/></ScalarVariable>
    <ScalarVariable name="JNom" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="rated jerk"><Real unit="mm/s3" start="640"/></ScalarVariable>
    <ScalarVariable name="SheaveDiameter" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real unit="mm" start="340"/></ScalarVariable>
    <ScalarVariable name="Roping" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real unit="1" start="2"/></ScalarVariable>
    <ScalarVariable name="Jeq" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="inertia of the whole installation at the sheave"><Real unit="kg.m2" start="30"/></ScalarVariable>
    <ScalarVariable name="TrqNom" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="nominal torque (100 %)"><Real unit="N.m" start="900"/></ScalarVariable>
    <ScalarVariable name="TrqStat0" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="static torque with the car at the lowest landing"><Real unit="%" start="0"/></ScalarVariable>
    <ScalarVariable name="TrqStatGrad" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="static torque per metre of car height"><Real unit="%/m" start="0"/></ScalarVariable>
    <ScalarVariable name="SpdBandwidth" valueReference="10" causality="parameter" variability="fixed" initial="exact"><Real unit="Hz" start="3"/></ScalarVariable>
    <ScalarVariable name="PosGain" valueReference="11" causality="parameter" variability="fixed" initial="exact"><Real unit="1/s" start="2"/></ScalarVariable>
    <ScalarVariable name="BrkLiftTime" valueReference="12" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="0.6"/></ScalarVariable>
    <ScalarVariable name="BrkDropTime" valueReference="13" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="0.4"/></ScalarVariable>
    <ScalarVariable name="LevelTol" valueReference="14" causality="parameter" variability="fixed" initial="exact"><Real unit="mm" start="1"/></ScalarVariable>
    <ScalarVariable name="SettleTime" valueReference="15" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="0.3"/></ScalarVariable>
    <ScalarVariable name="PosFbk" valueReference="16" causality="input" variability="continuous" description="car position above the lowest landing"><Real unit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="MotSpd" valueReference="17" causality="input" variability="continuous" description="motor (sheave) speed"><Real unit="rpm" start="0"/></ScalarVariable>
    <ScalarVariable name="TrqDem" valueReference="18" causality="output" variability="continuous" initial="exact" description="torque demand, percent of TrqNom"><Real unit="%" start="0"/></ScalarVariable>
    <ScalarVariable name="SpdRef" valueReference="19" causality="output" variability="continuous" initial="exact"><Real unit="mm/s" start="0"/></ScalarVariable>
    <ScalarVariable name="PosRef" valueReference="20" causality="output" variability="continuous" initial="exact"><Real unit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="SpdAct" valueReference="21" causality="output" variability="continuous" initial="exact"><Real unit="mm/s" start="0"/></ScalarVariable>
    <ScalarVariable name="FinalJerkDist" valueReference="22" causality="parameter" variability="fixed" initial="exact"><Real unit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="FloorStart" valueReference="0" causality="parameter" variability="fixed" initial="exact"><Integer start="7"/></ScalarVariable>
    <ScalarVariable name="FloorTarget" valueReference="1" causality="parameter" variability="fixed" initial="exact"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="State" valueReference="2" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="BrkOpen" valueReference="0" causality="output" variability="discrete" initial="exact"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="LandingsMm" valueReference="0" causality="parameter" variability="fixed" initial="exact"><String start="0 3000 6000 9000 12000 15000 18000"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
