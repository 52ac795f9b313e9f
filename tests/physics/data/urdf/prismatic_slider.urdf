<?xml version="1.0"?>
<!-- Test fixture (tests/physics/data/generate_fixtures.py): a prismatic slider carrying a
     revolute finger. Expected values: expected.json. -->
<robot name="prismatic_slider">
  <link name="rail">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.04 0.02"/></geometry>
    </collision>
  </link>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="3.33333333333e-05" ixy="0" ixz="0" iyy="3.33333333333e-05" iyz="0" izz="5.33333333333e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.02"/></geometry>
    </collision>
  </link>
  <link name="finger">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.54166666667e-05" ixy="0" ixz="0" iyy="1.54166666667e-05" iyz="0" izz="8.33333333333e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.01 0.01 0.06"/></geometry>
    </collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="rail"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.01" rpy="0 0 0.3"/>
    <axis xyz="2 0 0"/>
    <limit lower="-0.1" upper="0.2" effort="20" velocity="0.5"/>
  </joint>
  <joint name="finger_hinge" type="revolute">
    <parent link="carriage"/>
    <child link="finger"/>
    <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="0.7" velocity="5"/>
  </joint>
</robot>
