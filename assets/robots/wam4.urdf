<?xml version="1.0"?>
<!-- wam4: the 4-DoF Barrett WAM from published parameters (standard DH of
     libbarrett and the WAM manual; inertials of libbarrett). Base frame = DH frame 0 = the
     shoulder centre (J1/J2 intersection), z up along J1; the mounting surface is
     0.346 m below (frame "mount").
     Encoding: the URDF frame of link i is DH frame i-1 rotated by q_i about its z;
     joint i+1's origin is the fixed part Tz(d_i) Tx(a_i) Rx(alpha_i) of the DH row i.
     Link inertials are the DH-frame-i data moved into that frame (COM and rpy).
     Sources, choices and checks: assets/README.md. -->
<robot name="wam4">
  <material name="link_grey"><color rgba="0.80 0.80 0.82 1"/></material>
  <material name="joint_dark"><color rgba="0.22 0.22 0.25 1"/></material>
  <material name="base_dark"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="tip_orange"><color rgba="0.95 0.55 0.10 1"/></material>

  <!-- root link = DH frame 0 (shoulder centre); pedestal visuals below it -->
  <link name="base">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
    <visual name="base_plate">
      <origin xyz="-0.07 0 -0.321" rpy="0 0 0"/>
      <geometry><box size="0.3 0.24 0.05"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual name="base_box">
      <origin xyz="-0.06 0 -0.236" rpy="0 0 0"/>
      <geometry><box size="0.2 0.18 0.12"/></geometry>
      <material name="base_dark"/>
    </visual>
    <visual name="j1_column">
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.11"/></geometry>
      <material name="link_grey"/>
    </visual>
  </link>
  <!-- base mounting surface, 0.346 m below the shoulder -->
  <joint name="base_mount_joint" type="fixed">
    <parent link="base"/>
    <child link="mount"/>
    <origin xyz="0 0 -0.346" rpy="0 0 0"/>
  </joint>
  <!-- frame on the mounting surface below J1 -->
  <link name="mount">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <!-- J1 at DH frame 0; limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="77.3" velocity="1.5708"/>
  </joint>
  <link name="link1">
    <!-- link 1: libbarrett wam7w.conf and wam4.conf (links 1-3); mass 10.76768767 kg; com -0.00443422 0.12189039 -0.00066489 m in DH frame 1; I at COM, axes of DH frame 1 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="-0.00443422 -0.00066489 -0.12189039" rpy="-1.5707963267948966 0 0"/>
      <mass value="10.76768767"/>
      <inertia ixx="0.13488033" ixy="0.00213041" ixz="0.00012485" iyy="0.11328369" iyz="-0.00068555" izz="0.0904633"/>
    </inertial>
    <visual name="j1_housing">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
      <material name="link_grey"/>
    </visual>
    <visual name="shoulder">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <!-- J2: origin = DH row 1 (a, alpha, d); limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="160.6" velocity="1.0472"/>
  </joint>
  <link name="link2">
    <!-- link 2: libbarrett wam7w.conf and wam4.conf (links 1-3); mass 3.87493756 kg; com -0.00236983 0.03105614 0.01542114 m in DH frame 2; I at COM, axes of DH frame 2 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="-0.00236983 -0.01542114 0.03105614" rpy="1.5707963267948966 0 0"/>
      <mass value="3.87493756"/>
      <inertia ixx="0.02140958" ixy="-0.00027172" ixz="-2.461e-05" iyy="0.01377875" iyz="0.0018192" izz="0.01558906"/>
    </inertial>
    <visual name="j2_drum">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <!-- J3: origin = DH row 2 (a, alpha, d); limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="95.6" velocity="2.0944"/>
  </joint>
  <link name="link3">
    <!-- link 3: libbarrett wam7w.conf and wam4.conf (links 1-3); mass 1.80228141 kg; com -0.03825858 0.2075077 3.309e-05 m in DH frame 3; I at COM, axes of DH frame 3 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="0.00674142 3.309e-05 0.3424923" rpy="-1.5707963267948966 0 0"/>
      <mass value="1.80228141"/>
      <inertia ixx="0.05911077" ixy="0.00249612" ixz="-7.38e-06" iyy="0.0032455" iyz="1.767e-05" izz="0.05927043"/>
    </inertial>
    <visual name="upper_arm">
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.44"/></geometry>
      <material name="link_grey"/>
    </visual>
    <visual name="elbow_block">
      <origin xyz="0.0225 0 0.52" rpy="0 0 0"/>
      <geometry><box size="0.09 0.1 0.1"/></geometry>
      <material name="link_grey"/>
    </visual>
  </link>
  <!-- J4: origin = DH row 3 (a, alpha, d); limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.045 0 0.55" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.9" upper="3.1" effort="29.4" velocity="2.0944"/>
  </joint>
  <link name="link4">
    <!-- link 4: libbarrett wam4.conf = OpenRAVE wam4.kinbody.xml; mass 1.06513649 kg; com 0.01095471 -2.567e-05 0.140539 m in DH frame 4; I at COM, axes of DH frame 4 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="-0.03404529 -0.140539 -2.567e-05" rpy="1.5707963267948966 0 0"/>
      <mass value="1.06513649"/>
      <inertia ixx="0.01848577" ixy="-2.19e-06" ixz="0.00160868" iyy="0.01891658" iyz="-5.15e-06" izz="0.00197517"/>
    </inertial>
    <visual name="elbow">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.13"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <visual name="elbow_offset">
      <origin xyz="-0.0225 -0.02 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.1 0.1"/></geometry>
      <material name="link_grey"/>
    </visual>
    <visual name="forearm">
      <origin xyz="-0.045 -0.205 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.29"/></geometry>
      <material name="link_grey"/>
    </visual>
  </link>
  <!-- DH frame 4 then 0.35 m along z4 (MAN Table 4, blank outer link) -->
  <joint name="tool_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool"/>
    <origin xyz="-0.045 -0.35 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <!-- end-effector frame, orientation of DH frame 4 -->
  <link name="tool">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
    <visual name="tool_cap">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
</robot>
