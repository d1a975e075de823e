<?xml version="1.0"?>
<!-- A 7-joint test arm the library has never been tuned on (loosely after a KUKA LBR iiwa):
     a fixed, turned mount, one axis given as -z (Pinocchio's unaligned joint), a continuous
     last joint, a fixed flange and tool, a camera branch and two prismatic fingers. -->
<robot name="arm7">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.1 -0.2 0.05" rpy="0 0 0.3"/>
  </joint>
  <link name="base_link"/>
  <joint name="a1" type="revolute">
    <parent link="base_link"/><child link="l1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="1" velocity="1"/>
  </joint>
  <link name="l1"/>
  <joint name="a2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2025" rpy="1.5708 0 3.1416"/><axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="2.09" effort="1" velocity="1"/>
  </joint>
  <link name="l2"/>
  <joint name="a3" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.2045 0" rpy="1.5708 0 3.1416"/><axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="1" velocity="1"/>
  </joint>
  <link name="l3"/>
  <joint name="a4" type="revolute">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 0.2155" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="2.09" effort="1" velocity="1"/>
  </joint>
  <link name="l4"/>
  <joint name="camera_mount" type="fixed">
    <parent link="l4"/><child link="camera"/>
    <origin xyz="0.05 0 0.05" rpy="0 0.5 0"/>
  </joint>
  <link name="camera"/>
  <joint name="a5" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5708 3.1416 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="1" velocity="1"/>
  </joint>
  <link name="l5"/>
  <joint name="a6" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0 0 0.2155" rpy="1.5708 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2.09" upper="2.09" effort="1" velocity="1"/>
  </joint>
  <link name="l6"/>
  <joint name="a7" type="continuous">
    <parent link="l6"/><child link="l7"/>
    <origin xyz="0 0.081 0" rpy="-1.5708 3.1416 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="l7"/>
  <joint name="flange" type="fixed">
    <parent link="l7"/><child link="flange_link"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="flange_link"/>
  <joint name="tool_joint" type="fixed">
    <parent link="flange_link"/><child link="tool"/>
    <origin xyz="0 0.01 0.12" rpy="0.1 0 0"/>
  </joint>
  <link name="tool"/>
  <joint name="finger_left" type="prismatic">
    <parent link="flange_link"/><child link="left"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.03" effort="1" velocity="1"/>
  </joint>
  <link name="left"/>
  <joint name="finger_right" type="prismatic">
    <parent link="flange_link"/><child link="right"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.03" effort="1" velocity="1"/>
  </joint>
  <link name="right"/>
</robot>
