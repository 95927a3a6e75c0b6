<?xml version="1.0"?>
<!-- A revolute-prismatic-revolute chain for rcal's tests, written for rcal: a turntable
     (z), a telescopic arm sliding along an oblique axis, a wrist about y, a fixed tool
     flange. Not a real product; its numbers are chosen to be generic. -->
<robot name="rpr">
  <link name="base"/>
  <joint name="turn" type="continuous">
    <parent link="base"/>
    <child link="column"/>
    <origin xyz="0.05 -0.02 0.4" rpy="0.01 -0.02 0.3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="column"/>
  <joint name="slide" type="prismatic">
    <parent link="column"/>
    <child link="boom"/>
    <origin xyz="0.1 0 0.25" rpy="0 0.2 0"/>
    <axis xyz="1 0 0.1"/>
    <limit lower="0.1" upper="0.6" effort="100" velocity="0.5"/>
  </joint>
  <link name="boom"/>
  <joint name="wrist" type="revolute">
    <parent link="boom"/>
    <child link="hand"/>
    <origin xyz="0.3 0.02 -0.05" rpy="0.4 0 -0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="hand"/>
  <joint name="tool_flange" type="fixed">
    <parent link="hand"/>
    <child link="flange"/>
    <origin xyz="0 0 0.08" rpy="0 0 0.5"/>
  </joint>
  <link name="flange"/>
</robot>
