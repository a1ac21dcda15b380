<?xml version="1.0"?>
<!--
  A finger with the same three revolute joints as the U-R-S finger but another structure:
  the axis of joint 1 is tilted by `tilt` toward the palm centre and joint 2 sits a knuckle
  `knuckle` away from joint 1 along the finger. No closed form exists; the Pinocchio path
  (numeric IK, frame Jacobians) handles it. q = 0 points the finger radially outward.
  Uses finger_link from urs_finger.xacro.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="tilted_finger" params="k n palm_radius object_radius proximal distal tilt knuckle">
    <xacro:property name="azimuth" value="${2 * pi * (k - 1) / n}"/>

    <joint name="finger${k}_joint1" type="revolute">
      <parent link="palm"/>
      <child link="finger${k}_base"/>
      <origin xyz="${palm_radius * cos(azimuth)} ${palm_radius * sin(azimuth)} 0"
              rpy="0 ${-tilt} ${azimuth}"/>
      <axis xyz="0 0 1"/>
      <limit lower="$(arg joint1_lower)" upper="$(arg joint1_upper)" effort="100" velocity="10"/>
    </joint>
    <link name="finger${k}_base">
      <inertial>
        <mass value="0.05"/>
        <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
      </inertial>
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><sphere radius="${1.3 * joint_radius}"/></geometry>
        <material name="joint_material"/>
      </visual>
      <visual>
        <origin xyz="${0.5 * knuckle} 0 0" rpy="0 ${0.5 * pi} 0"/>
        <geometry><cylinder radius="${link_radius}" length="${knuckle}"/></geometry>
        <material name="link_material"/>
      </visual>
    </link>

    <joint name="finger${k}_joint2" type="revolute">
      <parent link="finger${k}_base"/>
      <child link="finger${k}_proximal"/>
      <origin xyz="${knuckle} 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="$(arg joint2_lower)" upper="$(arg joint2_upper)" effort="100" velocity="10"/>
    </joint>
    <xacro:finger_link name="finger${k}_proximal" length="${proximal}"/>

    <joint name="finger${k}_joint3" type="revolute">
      <parent link="finger${k}_proximal"/>
      <child link="finger${k}_distal"/>
      <origin xyz="${proximal} 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="$(arg joint3_lower)" upper="$(arg joint3_upper)" effort="100" velocity="10"/>
    </joint>
    <xacro:finger_link name="finger${k}_distal" length="${distal}"/>

    <joint name="finger${k}_tip_joint" type="fixed">
      <parent link="finger${k}_distal"/>
      <child link="finger${k}_tip"/>
      <origin xyz="${distal} 0 0" rpy="0 0 0"/>
    </joint>
    <link name="finger${k}_tip"/>

    <joint name="object_contact${k}_joint" type="fixed">
      <parent link="object"/>
      <child link="object_contact${k}"/>
      <origin xyz="${object_radius * cos(azimuth)} ${object_radius * sin(azimuth)} 0" rpy="0 0 0"/>
    </joint>
    <link name="object_contact${k}"/>

    <transmission name="finger${k}_base_drive">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="finger${k}_joint1">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
        <mechanicalReduction>1</mechanicalReduction>
      </joint>
      <actuator name="finger${k}_base_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
    </transmission>
    <transmission name="finger${k}_cable">
      <type>transmission_interface/DifferentialTransmission</type>
      <joint name="finger${k}_joint2">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
        <mechanicalReduction>1</mechanicalReduction>
      </joint>
      <joint name="finger${k}_joint3">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
        <mechanicalReduction>$(arg transmission_ratio)</mechanicalReduction>
      </joint>
      <actuator name="finger${k}_cable_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
    </transmission>

    <xacro:if value="${k &lt; n}">
      <xacro:tilted_finger k="${k + 1}" n="${n}" palm_radius="${palm_radius}"
                           object_radius="${object_radius}" proximal="${proximal}"
                           distal="${distal}" tilt="${tilt}" knuckle="${knuckle}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="tilted_finger_extensions" params="k n">
    <!-- Assembly mode: joint 1 within pi/2 of radial, the finger curled (theta_3 in [0, pi]) -->
    <finger name="finger${k}" tip_frame="finger${k}_tip" contact_frame="object_contact${k}"
            joints="finger${k}_joint1 finger${k}_joint2 finger${k}_joint3"
            ik_seed="0 2.0 1.2" ik_lower="${-0.5 * pi} ${-pi} 0" ik_upper="${0.5 * pi} ${pi} ${pi}"/>
    <spring joint="finger${k}_joint1" stiffness="$(arg joint1_stiffness)"
            rest_angle="$(arg joint1_rest_angle)"/>
    <spring joint="finger${k}_joint2" stiffness="$(arg joint2_stiffness)"
            rest_angle="$(arg joint2_rest_angle)"/>
    <spring joint="finger${k}_joint3" stiffness="$(arg joint3_stiffness)"
            rest_angle="$(arg joint3_rest_angle)"/>
    <loop type="contact_3d" frame1="finger${k}_tip" frame2="object_contact${k}"/>
    <xacro:if value="${k &lt; n}">
      <xacro:tilted_finger_extensions k="${k + 1}" n="${n}"/>
    </xacro:if>
  </xacro:macro>
</robot>
