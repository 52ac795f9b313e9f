<?xml version="1.0"?>
<!-- model.urdf: written by tests/scenario/data/generate_objects.py; do not edit by hand. -->
<robot name="scanned_bottle">
  <link name="scanned_bottle">
    <contact>
      <lateral_friction value="0.6"/>
    </contact>
    <inertial>
      <origin xyz="0.00399933570367 -0.00599963121792 -0.0303442894462" rpy="0 0 0"/>
      <mass value="0.31"/>
      <inertia ixx="0.0019995605852" ixy="9.69019886637e-05" ixz="6.04675717349e-05" iyy="0.00172985658518" iyz="0.000173444882775" izz="0.000712944064233"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry>
        <mesh filename="meshes/visual.obj" scale="1 1 1"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry>
        <mesh filename="meshes/collision.obj" scale="1 1 1"/>
      </geometry>
    </collision>
  </link>
</robot>
