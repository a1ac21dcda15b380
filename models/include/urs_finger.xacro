<?xml version="1.0"?>
<!--
  One U-R-S finger of the paper's hand (eqs. 10-11): joint 1 about +z through the base a_k,
  joints 2 and 3 about z_k = (sin theta_1, -cos theta_1, 0) through a_k and b_k, a spherical
  contact at the fingertip. Joint 1 has no origin yaw, so Pinocchio's q is the paper's theta.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="link_radius" value="0.035"/>
  <xacro:property name="joint_radius" value="0.06"/>

  <xacro:macro name="finger_link" params="name length">
    <link name="${name}">
      <inertial>
        <origin xyz="${0.5 * length} 0 0" rpy="0 0 0"/>
        <mass value="0.1"/>
        <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
      </inertial>
      <visual>
        <origin xyz="${0.5 * length} 0 0" rpy="0 ${0.5 * pi} 0"/>
        <geometry><cylinder radius="${link_radius}" length="${length}"/></geometry>
        <material name="link_material"/>
      </visual>
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><sphere radius="${joint_radius}"/></geometry>
        <material name="joint_material"/>
      </visual>
    </link>
  </xacro:macro>

  <xacro:macro name="urs_finger" params="k n palm_radius object_radius proximal distal cable_motors:=3">
    <xacro:property name="azimuth" value="${2 * pi * (k - 1) / n}"/>
    <xacro:property name="l_k" value="${float(str(proximal_lengths).split()[k - 1]) if str(proximal_lengths).strip() else proximal}"/>
    <xacro:property name="d_k" value="${float(str(distal_lengths).split()[k - 1]) if str(distal_lengths).strip() else distal}"/>

    <joint name="finger${k}_joint1" type="revolute">
      <parent link="palm"/>
      <child link="finger${k}_base"/>
      <origin xyz="${palm_radius * cos(azimuth)} ${palm_radius * sin(azimuth)} 0" rpy="0 0 0"/>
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
    </link>

    <joint name="finger${k}_joint2" type="revolute">
      <parent link="finger${k}_base"/>
      <child link="finger${k}_proximal"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="$(arg joint2_lower)" upper="$(arg joint2_upper)" effort="100" velocity="10"/>
    </joint>
    <xacro:finger_link name="finger${k}_proximal" length="${l_k}"/>

    <joint name="finger${k}_joint3" type="revolute">
      <parent link="finger${k}_proximal"/>
      <child link="finger${k}_distal"/>
      <origin xyz="${l_k} 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="$(arg joint3_lower)" upper="$(arg joint3_upper)" effort="100" velocity="10"/>
      <xacro:if value="${$(arg joint3_mimic) != 0}">
        <mimic joint="finger${k}_joint2" multiplier="$(arg joint3_mimic)"
               offset="$(arg joint3_mimic_offset)"/>
      </xacro:if>
    </joint>
    <xacro:finger_link name="finger${k}_distal" length="${d_k}"/>

    <joint name="finger${k}_tip_joint" type="fixed">
      <parent link="finger${k}_distal"/>
      <child link="finger${k}_tip"/>
      <origin xyz="${d_k} 0 0" rpy="0 0 0"/>
    </joint>
    <link name="finger${k}_tip"/>

    <!-- Contact point on the object, object frame, same azimuth as the finger base -->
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
      <actuator name="finger${k}_base_motor">
        <mechanicalReduction>1</mechanicalReduction>
      </actuator>
    </transmission>
    <xacro:unless value="${int(cable_motors) == 1}">
    <!-- One pulling cable over both flexion joints: tau_2 = r_2 t, tau_3 = r_3 t, r = r_3 / r_2 -->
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
        <actuator name="finger${k}_cable_motor">
          <mechanicalReduction>1</mechanicalReduction>
        </actuator>
      </transmission>
    </xacro:unless>

    <xacro:if value="${k &lt; n}">
      <xacro:urs_finger k="${k + 1}" n="${n}" palm_radius="${palm_radius}"
                        object_radius="${object_radius}" proximal="${proximal}" distal="${distal}"
                        cable_motors="${cable_motors}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="urs_fingers"
               params="k n palm_radius object_radius proximal distal cable_motors:=3">
    <xacro:urs_finger k="${k}" n="${n}" palm_radius="${palm_radius}"
                      object_radius="${object_radius}" proximal="${proximal}" distal="${distal}"
                      cable_motors="${cable_motors}"/>
    <!-- cable_motors = 1: the fingers' cables joined by a differential into one motor (equal
         tensions), one tendon over every finger's joints 2 and 3, after the base motors -->
    <xacro:if value="${int(cable_motors) == 1}">
      <transmission name="cable">
        <type>transmission_interface/DifferentialTransmission</type>
        <xacro:urs_cable_joints k="${k}" n="${n}"/>
        <actuator name="cable_motor">
          <mechanicalReduction>1</mechanicalReduction>
        </actuator>
      </transmission>
    </xacro:if>
  </xacro:macro>

  <!-- The joint entries of the joined cable for fingers k..n -->
  <xacro:macro name="urs_cable_joints" params="k n">
    <joint name="finger${k}_joint2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>1</mechanicalReduction>
    </joint>
    <joint name="finger${k}_joint3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>$(arg transmission_ratio)</mechanicalReduction>
    </joint>
    <xacro:if value="${k &lt; n}">
      <xacro:urs_cable_joints k="${k + 1}" n="${n}"/>
    </xacro:if>
  </xacro:macro>

  <!-- Entries of the <parallelgrasp> extension element for fingers k..n -->
  <xacro:macro name="urs_finger_extensions" params="k n">
    <!-- Assembly mode: the finger plane within pi/2 of the base azimuth, the finger curled
         (theta_3 in [0, pi]); numeric IK starts from ik_seed inside it -->
    <xacro:property name="seed_azimuth" value="${atan2(sin(2 * pi * (k - 1) / n), cos(2 * pi * (k - 1) / n))}"/>
    <finger name="finger${k}" tip_frame="finger${k}_tip" contact_frame="object_contact${k}"
            joints="finger${k}_joint1 finger${k}_joint2 finger${k}_joint3"
            ik_seed="${seed_azimuth} 2.0 1.2"
            ik_lower="${seed_azimuth - 0.5 * pi} ${-pi} 0"
            ik_upper="${seed_azimuth + 0.5 * pi} ${pi} ${pi}"/>
    <spring joint="finger${k}_joint1" stiffness="$(arg joint1_stiffness)"
            rest_angle="$(arg joint1_rest_angle)"/>
    <spring joint="finger${k}_joint2" stiffness="$(arg joint2_stiffness)"
            rest_angle="$(arg joint2_rest_angle)"/>
    <spring joint="finger${k}_joint3" stiffness="$(arg joint3_stiffness)"
            rest_angle="$(arg joint3_rest_angle)"/>
    <loop type="contact_3d" frame1="finger${k}_tip" frame2="object_contact${k}"/>
    <xacro:if value="${k &lt; n}">
      <xacro:urs_finger_extensions k="${k + 1}" n="${n}"/>
    </xacro:if>
  </xacro:macro>
</robot>
