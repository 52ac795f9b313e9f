<?xml version="1.0"?>
<!-- No <visual>: no exact surface. -->
<robot name="bottle">
  <link name="bottle">
    <inertial>
      <origin xyz="0 0 -0.022" rpy="0 0 0"/>
      <mass value="0.298"/>
      <inertia ixx="0.0017" iyy="0.0013" izz="0.0007" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <geometry><box size="0.09 0.15 0.25"/></geometry>
    </collision>
  </link>
</robot>
