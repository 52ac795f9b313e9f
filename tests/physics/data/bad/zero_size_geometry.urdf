<?xml version="1.0"?>
<!-- Test fixture (generate_fixtures.py): link 'proximal' has a box of zero width -->
<robot name="zero_size_geometry">
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="4e-6"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.04"/></geometry>
    </collision>
  </link>
  <link name="proximal">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="4e-6"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.02 0 0.04"/></geometry>
    </collision>
  </link>
  <joint name="knuckle" type="revolute">
    <parent link="palm"/>
    <child link="proximal"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="0.7" velocity="5"/>
  </joint>
</robot>
