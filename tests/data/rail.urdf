<?xml version="1.0"?>
<!-- A test chain with a prismatic rail: slide along an oblique axis, then six revolute joints. -->
<robot name="rail">
  <link name="base"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <origin xyz="0 0 0.2" rpy="0.2 0.1 0"/><axis xyz="0.6 0.8 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <link name="carriage"/>
  <joint name="j1" type="revolute">
    <parent link="carriage"/><child link="b1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="b1"/>
  <joint name="j2" type="revolute">
    <parent link="b1"/><child link="b2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="b2"/>
  <joint name="j3" type="revolute">
    <parent link="b2"/><child link="b3"/>
    <origin xyz="0.3 0 0" rpy="0 0.3 0"/><axis xyz="1 1 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="b3"/>
  <joint name="j4" type="revolute">
    <parent link="b3"/><child link="b4"/>
    <origin xyz="0.2 0 0.05" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="b4"/>
  <joint name="j5" type="revolute">
    <parent link="b4"/><child link="b5"/>
    <origin xyz="0 0.1 0.05" rpy="0.4 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="b5"/>
  <joint name="j6" type="revolute">
    <parent link="b5"/><child link="end"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="end"/>
</robot>
