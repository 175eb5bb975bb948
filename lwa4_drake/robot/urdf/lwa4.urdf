<?xml version="1.0"?>
<!--
  Schunk LWA4 (7 revolute joints) for lwa4_drake.

  Kinematics: the paper's Table 1, standard Denavit-Hartenberg
  (T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), all a_i = 0, theta_i = q_i).
  Body arm_k_link is DH frame k-1 turned by q_k about z_{k-1}; the fixed part
  Tz(d_k) Rx(alpha_k) of T_k is the origin of joint k+1. So DH frame k is
  arm_k_link * Tz(d_k) Rx(alpha_k), and DH frame 7 is arm_7_link itself.
  Tool point (lwa4_tool): the LWA4D flange, 0.0824 m along z7 from the wrist
  centre (ipa320/schunk_modular_robotics, lwa4d.urdf.xacro).

  Collision: capsules of radius 0.04 m on the segments base->shoulder (paper
  link 1, on arm_1_link), shoulder->elbow (paper "link two", on arm_3_link),
  elbow->wrist (paper link 3, on arm_5_link) and wrist->flange (paper link 4,
  on arm_7_link). Each capsule's axis runs from z = 0 to z = length in its
  body frame.

  Inertia: the paper's CAD model is not public. ASSUMPTION: the masses are the
  public estimates commented out in ipa320 lwa4d.urdf.xacro (3.6, 2.0, 2.0, 1.2,
  1.2, 1.9, 0.05 kg); each body is a solid cylinder of radius 0.06 m along its
  z axis, over its segment (centre of mass at the segment midpoint) or, for a
  joint housing, 0.12 m long and centred on the body origin.

  Limits: LWA4D position/velocity/effort limits from the same xacro (with its
  0.02 rad margin already applied).
-->
<robot name="lwa4">
  <link name="base_link">
    <visual><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.09" length="0.04"/></geometry><material name="lwa4_grey"><color rgba="0.35 0.35 0.38 1"/></material></visual>
  </link>
  <link name="arm_1_link">
    <inertial><origin xyz="0 0 0.15"/><mass value="3.6"/><inertia ixx="0.03024" ixy="0" ixz="0" iyy="0.03024" iyz="0" izz="0.00648"/></inertial>
    <visual><origin xyz="0 0 0.15"/><geometry><capsule radius="0.04" length="0.3"/></geometry><material name="lwa4_blue"><color rgba="0.2 0.45 0.8 1"/></material></visual>
    <collision name="link1"><origin xyz="0 0 0.15"/><geometry><capsule radius="0.04" length="0.3"/></geometry></collision>
  </link>
  <link name="arm_2_link">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/><inertia ixx="0.0042" ixy="0" ixz="0" iyy="0.0042" iyz="0" izz="0.0036"/></inertial>
    <visual><geometry><sphere radius="0.055"/></geometry><material name="lwa4_grey"/></visual>
  </link>
  <link name="arm_3_link">
    <inertial><origin xyz="0 0 0.164"/><mass value="2.0"/><inertia ixx="0.0197306667" ixy="0" ixz="0" iyy="0.0197306667" iyz="0" izz="0.0036"/></inertial>
    <visual><origin xyz="0 0 0.164"/><geometry><capsule radius="0.04" length="0.328"/></geometry><material name="lwa4_blue"><color rgba="0.2 0.45 0.8 1"/></material></visual>
    <collision name="link2"><origin xyz="0 0 0.164"/><geometry><capsule radius="0.04" length="0.328"/></geometry></collision>
  </link>
  <link name="arm_4_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.2"/><inertia ixx="0.00252" ixy="0" ixz="0" iyy="0.00252" iyz="0" izz="0.00216"/></inertial>
    <visual><geometry><sphere radius="0.055"/></geometry><material name="lwa4_grey"/></visual>
  </link>
  <link name="arm_5_link">
    <inertial><origin xyz="0 0 0.158624"/><mass value="1.2"/><inertia ixx="0.0111446294" ixy="0" ixz="0" iyy="0.0111446294" iyz="0" izz="0.00216"/></inertial>
    <visual><origin xyz="0 0 0.158624"/><geometry><capsule radius="0.04" length="0.317248"/></geometry><material name="lwa4_blue"><color rgba="0.2 0.45 0.8 1"/></material></visual>
    <collision name="link3"><origin xyz="0 0 0.158624"/><geometry><capsule radius="0.04" length="0.317248"/></geometry></collision>
  </link>
  <link name="arm_6_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.9"/><inertia ixx="0.00399" ixy="0" ixz="0" iyy="0.00399" iyz="0" izz="0.00342"/></inertial>
    <visual><geometry><sphere radius="0.055"/></geometry><material name="lwa4_grey"/></visual>
  </link>
  <link name="arm_7_link">
    <inertial><origin xyz="0 0 0.0412"/><mass value="0.05"/><inertia ixx="7.32906667e-05" ixy="0" ixz="0" iyy="7.32906667e-05" iyz="0" izz="9e-05"/></inertial>
    <visual><origin xyz="0 0 0.0412"/><geometry><capsule radius="0.04" length="0.0824"/></geometry><material name="lwa4_blue"><color rgba="0.2 0.45 0.8 1"/></material></visual>
    <collision name="link4"><origin xyz="0 0 0.0412"/><geometry><capsule radius="0.04" length="0.0824"/></geometry></collision>
  </link>
  <joint name="arm_1_joint" type="revolute">
    <parent link="base_link"/><child link="arm_1_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.12" upper="3.12" velocity="0.436" effort="216"/>
  </joint>
  <joint name="arm_2_joint" type="revolute">
    <parent link="arm_1_link"/><child link="arm_2_link"/>
    <origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.12" upper="2.12" velocity="0.436" effort="216"/>
  </joint>
  <joint name="arm_3_joint" type="revolute">
    <parent link="arm_2_link"/><child link="arm_3_link"/>
    <origin xyz="0 0 0.0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.12" upper="3.12" velocity="0.419" effort="81.5"/>
  </joint>
  <joint name="arm_4_joint" type="revolute">
    <parent link="arm_3_link"/><child link="arm_4_link"/>
    <origin xyz="0 0 0.328" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.16" upper="2.16" velocity="0.419" effort="81.5"/>
  </joint>
  <joint name="arm_5_joint" type="revolute">
    <parent link="arm_4_link"/><child link="arm_5_link"/>
    <origin xyz="0 0 0.0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.12" upper="3.12" velocity="0.436" effort="20.7"/>
  </joint>
  <joint name="arm_6_joint" type="revolute">
    <parent link="arm_5_link"/><child link="arm_6_link"/>
    <origin xyz="0 0 0.317248" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.07" upper="2.07" velocity="1.257" effort="15"/>
  </joint>
  <joint name="arm_7_joint" type="revolute">
    <parent link="arm_6_link"/><child link="arm_7_link"/>
    <origin xyz="0 0 0.0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.94" upper="2.94" velocity="1.257" effort="15"/>
  </joint>
  <link name="lwa4_tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="arm_7_link"/><child link="lwa4_tool"/><origin xyz="0 0 0.0824" rpy="0 0 0"/>
  </joint>
  <transmission name="arm_1_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_1_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_1_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="arm_2_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_2_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_2_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="arm_3_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_3_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_3_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="arm_4_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_4_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_4_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="arm_5_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_5_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_5_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="arm_6_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_6_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_6_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="arm_7_transmission"><type>transmission_interface/SimpleTransmission</type><joint name="arm_7_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name="arm_7_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
</robot>
