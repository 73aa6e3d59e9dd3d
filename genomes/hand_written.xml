<?xml version="1.0" encoding="UTF-8"?>
<!-- A hand-written rule in the evolved genomes' format, one tree per state, to
     show the format and as a baseline: impatience grows with explored ground
     (lowestPH), and a chain smaller than the largest known (moduleImpact) leaves.
     It is deliberately naive (its Snakebots break up at once on explored ground).
     Run it with `snakeswarm run`, naming this file as the controller. -->
<genome xmlns="urn:snakeswarm:gp:genome:1" trees="5">
  <tree name="state0">
    <div><var name="lowestPH"/><const type="int">100</const></div>
  </tree>
  <tree name="state1">
    <div>
      <div><var name="lowestPH"/><const type="int">100</const></div>
      <const type="int">3</const>
    </div>
  </tree>
  <tree name="state2">
    <sub>
      <div><var name="lowestPH"/><const type="int">100</const></div>
      <mul><var name="largestModuleSize"/><const type="int">10</const></mul>
    </sub>
  </tree>
  <tree name="state3">
    <mul><var name="moduleImpact"/><const type="int">5</const></mul>
  </tree>
  <tree name="state4">
    <mul><var name="moduleImpact"/><const type="int">5</const></mul>
  </tree>
</genome>
