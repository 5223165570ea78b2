<?xml version="1.0"?>
<!-- wam7: the 7-DoF Barrett WAM from published parameters (standard DH of
     libbarrett and the WAM manual; inertials of libbarrett). Base frame = DH frame 0 = the
     shoulder centre (J1/J2 intersection), z up along J1; the mounting surface is
     0.346 m below (frame "mount").
     Encoding: the URDF frame of link i is DH frame i-1 rotated by q_i about its z;
     joint i+1's origin is the fixed part Tz(d_i) Tx(a_i) Rx(alpha_i) of the DH row i.
     Link inertials are the DH-frame-i data moved into that frame (COM and rpy).
     Sources, choices and checks: assets/README.md. -->
<robot name="wam7">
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
    <!-- link 4: libbarrett wam7w.conf (set A); mass 2.17266212 kg; com 0.00553408 6.822e-05 0.11927695 m in DH frame 4; I at COM, axes of DH frame 4 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="-0.03946592 -0.11927695 6.822e-05" rpy="1.5707963267948966 0 0"/>
      <mass value="2.17266212"/>
      <inertia ixx="0.01067491" ixy="-4.503e-05" ixz="0.00135557" iyy="0.01058659" iyz="0.00011002" izz="0.00282036"/>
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
      <origin xyz="-0.045 -0.15 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.22"/></geometry>
      <material name="link_grey"/>
    </visual>
  </link>
  <!-- J5: origin = DH row 4 (a, alpha, d); limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="-0.045 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.76" upper="1.24" effort="11.6" velocity="4.1888"/>
  </joint>
  <link name="link5">
    <!-- link 5: libbarrett wam7w.conf (set A); mass 0.35655692 kg; com 5.483e-05 0.02886286 0.00148493 m in DH frame 5; I at COM, axes of DH frame 5 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="5.483e-05 0.00148493 0.27113714" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.35655692"/>
      <inertia ixx="0.00037112" ixy="8e-08" ixz="3e-08" iyy="0.00019434" iyz="1.613e-05" izz="0.00038209"/>
    </inertial>
    <visual name="wrist_base">
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
      <material name="link_grey"/>
    </visual>
    <visual name="wrist_yaw">
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <!-- J6: origin = DH row 5 (a, alpha, d); limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.3" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="11.6" velocity="4.1888"/>
  </joint>
  <link name="link6">
    <!-- link 6: libbarrett wam7w.conf (set A); mass 0.40915886 kg; com -5.923e-05 -0.01686123 0.02419052 m in DH frame 6; I at COM, axes of DH frame 6 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="-5.923e-05 -0.02419052 -0.01686123" rpy="1.5707963267948966 0 0"/>
      <mass value="0.40915886"/>
      <inertia ixx="0.00054889" ixy="-1.9e-07" ixz="1e-07" iyy="0.00023846" iyz="4.43e-05" izz="0.00045133"/>
    </inertial>
    <visual name="wrist_pitch">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.11"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <!-- J7: origin = DH row 6 (a, alpha, d); limits MAN Table 6, effort ORW7 maxtorque, velocity ORW7 maxvel -->
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="2.7" velocity="1.0472"/>
  </joint>
  <link name="link7">
    <!-- link 7: libbarrett wam7w.conf (set A); mass 0.0754827 kg; com 0.00014836 7.252e-05 -0.00335185 m in DH frame 7 (d7 = 0.06 m: the flange); I at COM, axes of DH frame 7 (rpy), off-diagonals negated (product -> tensor) -->
    <inertial>
      <origin xyz="0.00014836 7.252e-05 0.05664815" rpy="0 0 0"/>
      <mass value="0.0754827"/>
      <inertia ixx="3.911e-05" ixy="-1.9e-07" ixz="0" iyy="3.877e-05" iyz="0" izz="7.614e-05"/>
    </inertial>
    <visual name="wrist_roll">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
      <material name="link_grey"/>
    </visual>
    <visual name="flange_disc">
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.01"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
  <!-- DH frame 7 with d7 = 0: the J5/J6/J7 intersection, frame 7 orientation -->
  <joint name="wrist_center_joint" type="fixed">
    <parent link="link7"/>
    <child link="wrist_center"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- end-effector frame of the thesis -->
  <link name="wrist_center">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <!-- tool plate: 0.06 m along z7 (MAN Table 5, ORW7, JHU) -->
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <!-- tool flange frame -->
  <link name="flange">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <!-- a pen held in the tool plate, its tip 0.20 m beyond the flange (the writing scenarios:
       every link stays well behind the page, so the class sees the word) -->
  <joint name="pen_joint" type="fixed">
    <parent link="link7"/>
    <child link="pen"/>
    <origin xyz="0 0 0.26" rpy="0 0 0"/>
  </joint>
  <!-- pen tip frame -->
  <link name="pen">
    <!-- frame-only link: placeholder inertial (1e-9 kg), negligible -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-09"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
</robot>
