<?xml version="1.0"?>
<!-- An inertia that breaks the triangle inequality (izz > ixx + iyy). -->
<robot name="bottle">
  <link name="bottle">
    <inertial>
      <origin xyz="0 0 -0.022" rpy="0 0 0"/>
      <mass value="0.298"/>
      <inertia ixx="0.0017" iyy="0.0013" izz="0.0035" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <geometry><mesh filename="../../../assets/objects/detergent_bottle.obj"/></geometry>
    </visual>
  </link>
</robot>
