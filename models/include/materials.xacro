<?xml version="1.0"?>
<!-- Named materials of the hand; colours are "r g b a" strings passed from the top-level args. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="hand_materials" params="palm link joint object">
    <material name="palm_material"><color rgba="${palm}"/></material>
    <material name="link_material"><color rgba="${link}"/></material>
    <material name="joint_material"><color rgba="${joint}"/></material>
    <material name="object_material"><color rgba="${object}"/></material>
  </xacro:macro>
</robot>
