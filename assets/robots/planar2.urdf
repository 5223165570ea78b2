<?xml version="1.0"?>
<!-- planar2: the 2-DoF horizontal planar arm of the thesis (Table 3.1).
     Joints revolute about +z; each link lies along +x of its joint frame at q = 0.
     Sources and checks: assets/README.md. -->
<robot name="planar2">
  <material name="link_grey"><color rgba="0.80 0.80 0.82 1"/></material>
  <material name="joint_dark"><color rgba="0.22 0.22 0.25 1"/></material>
  <material name="base_dark"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="tip_orange"><color rgba="0.95 0.55 0.10 1"/></material>

  <!-- root link: world frame at joint 1; fixed base, so its inertial is irrelevant -->
  <link name="base">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
    <visual name="base_disc">
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.04"/></geometry>
      <material name="base_dark"/>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="30" velocity="10"/>
  </joint>
  <!-- link 1: l1 = 0.32 m along +x -->
  <link name="link1">
    <!-- Table 3.1: m1=9.244 kg, r1=0.16 m, I1=0.2097 kg m^2 (izz); iyy=izz, ixx=m*(0.04 m)^2/2 (not in the thesis, irrelevant for planar motion) -->
    <inertial>
      <origin xyz="0.16 0 0" rpy="0 0 0"/>
      <mass value="9.244"/>
      <inertia ixx="0.007395" ixy="0" ixz="0" iyy="0.2097" iyz="0" izz="0.2097"/>
    </inertial>
    <visual name="joint1_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual name="link1_bar">
      <origin xyz="0.16 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.32"/></geometry>
      <material name="link_grey"/>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.32 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="6" velocity="10"/>
  </joint>
  <!-- link 2: l2 = 0.21 m along +x -->
  <link name="link2">
    <!-- Table 3.1: m2=3.529 kg, r2=0.046 m, I2=0.0206 kg m^2 (izz); iyy=izz, ixx=m*(0.04 m)^2/2 (not in the thesis, irrelevant for planar motion) -->
    <inertial>
      <origin xyz="0.046 0 0" rpy="0 0 0"/>
      <mass value="3.529"/>
      <inertia ixx="0.002823" ixy="0" ixz="0" iyy="0.0206" iyz="0" izz="0.0206"/>
    </inertial>
    <visual name="joint2_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.05"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual name="link2_bar">
      <origin xyz="0.105 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.21"/></geometry>
      <material name="link_grey"/>
    </visual>
  </link>
  <!-- end of the last link -->
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.21 0 0" rpy="0 0 0"/>
  </joint>
  <!-- end-effector frame, same orientation as the last link -->
  <link name="tip">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
    <visual name="tip_marker">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.018"/></geometry>
      <material name="tip_orange"/>
    </visual>
  </link>
</robot>
