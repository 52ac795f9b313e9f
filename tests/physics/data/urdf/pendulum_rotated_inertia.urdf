<?xml version="1.0"?>
<!-- Test fixture (tests/physics/data/generate_fixtures.py): a double pendulum whose link
     inertias are non-diagonal in rotated inertial frames. Expected values: expected.json. -->
<robot name="pendulum_rotated_inertia">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.05"/></geometry>
    </collision>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0.01 -0.15" rpy="0.3 -0.2 0.5"/>
      <mass value="0.5"/>
      <inertia ixx="0.00364383947024" ixy="0.000120901571772" ixz="-0.000889281073767" iyy="0.00329899730753" iyz="0.000763167736272" izz="0.00145716322223"/>
    </inertial>
    <collision>
      <origin xyz="0 0.01 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.3"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="-0.4 0.25 1.1"/>
      <mass value="0.3"/>
      <inertia ixx="0.00103538737479" ixy="9.2962586382e-05" ixz="0.000325473168127" iyy="0.00098784385571" iyz="-0.000299681604637" izz="0.000776768769498"/>
    </inertial>
    <collision>
      <origin xyz="0.005 0 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="10"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 -0.3" rpy="0.1 0 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="3" velocity="10"/>
  </joint>
</robot>
