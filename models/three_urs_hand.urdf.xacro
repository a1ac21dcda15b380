<?xml version="1.0"?>
<!--
  The paper's three-fingered underactuated hand (3-URS, Sec. III, Fig. 3).

  Every dimension and design parameter is a xacro arg; `parallelgrasp model` with set name=value
  generates a variant. Lengths in model units (the paper's are dimensionless), angles in rad,
  stiffness in torque per rad. The <parallelgrasp> element at the end carries what URDF lacks
  (fingers, springs, contacts); see the README's section "The model".
-->
<robot name="three_urs_hand" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- Geometry -->
  <xacro:arg name="finger_count" default="3"/>
  <xacro:arg name="palm_diameter" default="2"/>
  <xacro:arg name="object_diameter" default="0.75"/>
  <xacro:arg name="proximal_length" default="1"/>
  <xacro:arg name="distal_length" default="0.667"/>
  <!-- Per-finger link lengths, "l_1 l_2 ... l_n"; empty: every finger uses the value above -->
  <xacro:arg name="proximal_lengths" default=""/>
  <xacro:arg name="distal_lengths" default=""/>
  <!-- Joint limits [rad]: joint 1 a full turn either way, joints 2 and 3 in [0, pi] -->
  <xacro:arg name="joint1_lower" default="${-2*pi}"/>
  <xacro:arg name="joint1_upper" default="${2*pi}"/>
  <xacro:arg name="joint2_lower" default="0"/>
  <xacro:arg name="joint2_upper" default="${pi}"/>
  <xacro:arg name="joint3_lower" default="0"/>
  <xacro:arg name="joint3_upper" default="${pi}"/>
  <!-- Torsional springs, c_tau = -K (theta - delta); the paper's hand, eq. (14) -->
  <xacro:arg name="joint1_stiffness" default="0"/>
  <xacro:arg name="joint1_rest_angle" default="0"/>
  <xacro:arg name="joint2_stiffness" default="0.5"/>
  <xacro:arg name="joint2_rest_angle" default="0"/>
  <xacro:arg name="joint3_stiffness" default="2"/>
  <xacro:arg name="joint3_rest_angle" default="0"/>
  <!-- Cable coupling of joints 2 and 3: tau_3 = r tau_2 (r = r_3 / r_2, pulley radii) -->
  <xacro:arg name="transmission_ratio" default="1"/>
  <!-- A linkage coupling each finger's distal joint to its proximal one, as a URDF <mimic>:
       theta_k3 = joint3_mimic * theta_k2 + joint3_mimic_offset (0: no coupling, the paper's
       hand). Each finger then has two coordinates and the grasp three DoF. -->
  <xacro:arg name="joint3_mimic" default="0"/>
  <xacro:arg name="joint3_mimic_offset" default="0"/>
  <!-- Cable motors: 3 (one a finger's cable; any finger count) or 1 (the cables joined by a
       differential into one motor, cable_motor: equal tensions) -->
  <xacro:arg name="cable_motors" default="3"/>
  <!-- Hard-finger contact, Coulomb friction coefficient -->
  <xacro:arg name="friction" default="0.7"/>
  <!-- Colours, "r g b a" -->
  <xacro:arg name="palm_color" default="0.55 0.57 0.62 1"/>
  <xacro:arg name="link_color" default="0.20 0.45 0.80 1"/>
  <xacro:arg name="joint_color" default="0.95 0.70 0.15 1"/>
  <xacro:arg name="object_color" default="0.30 0.75 0.40 0.9"/>

  <xacro:property name="finger_count" value="$(arg finger_count)"/>
  <xacro:property name="palm_radius" value="${0.5 * $(arg palm_diameter)}"/>
  <xacro:property name="object_radius" value="${0.5 * $(arg object_diameter)}"/>
  <xacro:property name="proximal_length" value="$(arg proximal_length)"/>
  <xacro:property name="distal_length" value="$(arg distal_length)"/>
  <xacro:property name="proximal_lengths" value="$(arg proximal_lengths)"/>
  <xacro:property name="distal_lengths" value="$(arg distal_lengths)"/>

  <xacro:include filename="include/materials.xacro"/>
  <xacro:include filename="include/urs_finger.xacro"/>

  <xacro:hand_materials palm="$(arg palm_color)" link="$(arg link_color)"
                        joint="$(arg joint_color)" object="$(arg object_color)"/>

  <link name="palm">
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="${1.15 * palm_radius}" length="0.05"/></geometry>
      <material name="palm_material"/>
    </visual>
  </link>

  <!-- The grasped object: a free body carrying one contact frame per finger -->
  <joint name="object_joint" type="floating">
    <parent link="palm"/>
    <child link="object"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="object">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="${object_radius}" length="0.08"/></geometry>
      <material name="object_material"/>
    </visual>
  </link>

  <xacro:urs_fingers k="1" n="${finger_count}"
                     palm_radius="${palm_radius}" object_radius="${object_radius}"
                     proximal="${proximal_length}" distal="${distal_length}"
                     cable_motors="$(arg cable_motors)"/>

  <parallelgrasp version="1" palm_link="palm" object_link="object"
                 object_joint="object_joint" friction="$(arg friction)">
    <xacro:urs_finger_extensions k="1" n="${finger_count}"/>
  </parallelgrasp>
</robot>
