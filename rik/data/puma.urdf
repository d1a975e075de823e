<?xml version="1.0"?>
<!-- The PUMA of the paper, eq. (19) (after Lee, 1982), with a2 = 0.432, d2 = 0.0745,
     d4 = 0.432, d6 = 0.056 m. Joint 1 turns about the base z axis; the shoulder sits d2 along
     the turned y axis; joints 2 and 3 turn about y with the upper arm a2 along x and the forearm
     d4 along z; the wrist joints turn about z (4), y (5) and z (6); the tool point lies d6
     along the approach (z) axis of joint 6, so q6 does not move it. The paper
     states no joint limits: every joint is continuous. -->
<robot name="puma">
  <link name="base"/>
  <joint name="joint1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link1"/>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.0745 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="link2"/>
  <joint name="joint3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.432 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="link3"/>
  <joint name="joint4" type="continuous">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.432" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link4"/>
  <joint name="joint5" type="continuous">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="link5"/>
  <joint name="joint6" type="continuous">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link6"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 0.056" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
