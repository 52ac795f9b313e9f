<?xml version="1.0"?>
<!-- Two links and a joint: not an object. -->
<robot name="bottle">
  <link name="bottle">
    <inertial>
      <origin xyz="0 0 -0.022" rpy="0 0 0"/>
      <mass value="0.298"/>
      <inertia ixx="0.0017" iyy="0.0013" izz="0.0007" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <geometry><mesh filename="../../../assets/objects/detergent_bottle.obj"/></geometry>
    </visual>
  </link>
  <link name="lid"/>
  <joint name="lid_joint" type="fixed"><parent link="bottle"/><child link="lid"/></joint>
</robot>
