<?xml version="1.0"?>
<!-- No <inertial>: the scenario must give the mass. -->
<robot name="bottle">
  <link name="bottle">
    <visual>
      <geometry><mesh filename="../../../assets/objects/detergent_bottle.obj"/></geometry>
    </visual>
  </link>
</robot>
