<?xml version="1.0"?>
<package format="2">
  <name>allegro_style_description</name>
  <version>0.1.0</version>
  <description>Test fixture of bigrasp: a right-hand description package in the layout of public ROS
    hand descriptions (urdf/, meshes/, package:// URIs), with the Allegro hand's dimensions.</description>
  <maintainer email="bigrasp@example.invalid">bigrasp</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>urdf</exec_depend>
  <export/>
</package>
