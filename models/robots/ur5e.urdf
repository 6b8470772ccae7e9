<?xml version="1.0"?>
<!--
  ur5e: Universal Robots UR5e collaborative arm, primitive geometry only (cylinders),
  no meshes, no package:// URIs.

  Kinematics: public UR5e DH parameters (Universal Robots, "DH parameters for
  calculations of kinematics and dynamics"):
    d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 [m]
    alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), all theta offsets 0.
  Joint/link layout follows Universal Robots' ur_description (ur.urdf.xacro /
  ur_macro.xacro with ur5e default_kinematics): base_link, base_link_inertia
  (base_link rotated by pi about z), shoulder_link, upper_arm_link, forearm_link,
  wrist_1_link, wrist_2_link, wrist_3_link, flange, tool0, plus the "base" frame
  (= the DH base frame, base_link rotated by pi about z, as in ur_description).
  Hence X_base_link_tool0(q) = RotZ(pi) * DH(q) and tool0 (+z out of the flange)
  equals the DH end frame.

  Limits: +/-2 pi on all joints except elbow_joint +/-pi (as in ur_description);
  velocity pi rad/s on all joints; effort 150 Nm (size-3 joints) / 28 Nm (wrist).
  Masses from UR5e data (ur_description physical_parameters.yaml):
  base 4.0, shoulder 3.761, upper arm 8.058, forearm 2.846, wrist_1 1.37,
  wrist_2 1.3, wrist_3 0.365 kg (total ~21.7 kg). Inertias are solid-cylinder
  approximations; centres of mass approximate.

  Collision geometry: 17 spheres, each covering one visual cylinder or a stretch of it
  (radius ≥ the half-diagonal of the part it covers plus half the spacing), a
  conservative cover of every visual solid. Collision filters: the shoulder
  (base_link .. upper_arm_link) and the wrist (wrist_1_link .. tool0) are ignored
  among themselves, as their spheres overlap in every one of 200 random configurations
  (measured); so are the forearm and wrist_2_link, across the short wrist_1_link: the
  forearm's end sphere and wrist 2's overlap in 173 of those 200 (by up to 40 mm; their
  centres stay 0.10-0.14 m apart whatever wrist 1 does), which made every path with
  self_collision collide. Drake already ignores bodies joined by a joint.
-->
<robot name="ur5e" xmlns:drake="http://drake.mit.edu">
  <material name="ur_grey"><color rgba="0.7 0.7 0.72 1.0"/></material>
  <material name="ur_blue"><color rgba="0.35 0.6 0.85 1.0"/></material>
  <material name="ur_dark"><color rgba="0.15 0.15 0.15 1.0"/></material>

  <link name="base_link">
  </link>

  <link name="base_link_inertia">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.008324999999999999" ixy="0" ixz="0" iyy="0.008324999999999999" iyz="0" izz="0.01125"/>
    </inertial>
    <visual name="base">
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision name="base_link_inertia_sphere_00">
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
  </link>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.02561 0.00193" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.010436775" ixy="0" ixz="0" iyy="0.010436775" iyz="0" izz="0.006769799999999999"/>
    </inertial>
    <visual name="shoulder">
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual name="shoulder_side">
      <origin xyz="0 -0.06 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="shoulder_link_sphere_00">
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
    </collision>
    <collision name="shoulder_link_sphere_01">
      <origin xyz="0 -0.06 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.085"/></geometry>
    </collision>
  </link>

  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.138" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.011748564" ixy="0" ixz="0" iyy="0.1271639695" iyz="0" izz="0.1271639695"/>
    </inertial>
    <visual name="shoulder_hub">
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.062" length="0.14"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual name="upper_arm_tube">
      <origin xyz="-0.2125 0 0.138" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.045" length="0.34"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="elbow_hub">
      <origin xyz="-0.425 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.13"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="upper_arm_link_sphere_00">
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.094"/></geometry>
    </collision>
    <collision name="upper_arm_link_sphere_01">
      <origin xyz="-0.07 0 0.138" rpy="0 0 0"/>
      <geometry><sphere radius="0.066"/></geometry>
    </collision>
    <collision name="upper_arm_link_sphere_02">
      <origin xyz="-0.165 0 0.138" rpy="0 0 0"/>
      <geometry><sphere radius="0.066"/></geometry>
    </collision>
    <collision name="upper_arm_link_sphere_03">
      <origin xyz="-0.26 0 0.138" rpy="0 0 0"/>
      <geometry><sphere radius="0.066"/></geometry>
    </collision>
    <collision name="upper_arm_link_sphere_04">
      <origin xyz="-0.355 0 0.138" rpy="0 0 0"/>
      <geometry><sphere radius="0.066"/></geometry>
    </collision>
    <collision name="upper_arm_link_sphere_05">
      <origin xyz="-0.425 0 0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.088"/></geometry>
    </collision>
  </link>

  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.196 0 0.007" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0022768000000000003" ixy="0" ixz="0" iyy="0.037619575886666666" iyz="0" izz="0.037619575886666666"/>
    </inertial>
    <visual name="forearm_tube">
      <origin xyz="-0.196 0 0.03" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.038" length="0.31"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="wrist_1_hub">
      <origin xyz="-0.3922 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="forearm_link_sphere_00">
      <origin xyz="-0.065 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.056"/></geometry>
    </collision>
    <collision name="forearm_link_sphere_01">
      <origin xyz="-0.145 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.056"/></geometry>
    </collision>
    <collision name="forearm_link_sphere_02">
      <origin xyz="-0.225 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.056"/></geometry>
    </collision>
    <collision name="forearm_link_sphere_03">
      <origin xyz="-0.305 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.056"/></geometry>
    </collision>
    <collision name="forearm_link_sphere_04">
      <origin xyz="-0.3922 0 0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>

  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.0018 0.01634" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.0023375625000000002" ixy="0" ixz="0" iyy="0.0023375625000000002" iyz="0" izz="0.0013871250000000001"/>
    </inertial>
    <visual name="wrist_1">
      <origin xyz="0 -0.04 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="wrist_1_link_sphere_00">
      <origin xyz="0 -0.04 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.067"/></geometry>
    </collision>
  </link>

  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.0018 0.01634" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.002218125" ixy="0" ixz="0" iyy="0.002218125" iyz="0" izz="0.00131625"/>
    </inertial>
    <visual name="wrist_2">
      <origin xyz="0 0.04 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="wrist_2_link_sphere_00">
      <origin xyz="0 0.04 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.067"/></geometry>
    </collision>
  </link>

  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00021215625" ixy="0" ixz="0" iyy="0.00021215625" iyz="0" izz="0.00036956249999999994"/>
    </inertial>
    <visual name="wrist_3">
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
      <material name="ur_dark"/>
    </visual>
    <collision name="wrist_3_link_sphere_00">
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <link name="base">
  </link>

  <link name="flange">
  </link>

  <link name="tool0">
  </link>

  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/>
  </joint>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="1.5707963267948966 3.141592653589793 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>

  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>

  <!-- "base" = DH base frame (ur_description: base_link rotated by pi about z). -->
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <!-- Collision filters (see the collision-geometry note at the top of this file). -->
  <drake:collision_filter_group name="shoulder">
    <drake:member link="base_link"/>
    <drake:member link="base_link_inertia"/>
    <drake:member link="shoulder_link"/>
    <drake:member link="upper_arm_link"/>
    <drake:ignored_collision_filter_group name="shoulder"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="wrist">
    <drake:member link="wrist_1_link"/>
    <drake:member link="wrist_2_link"/>
    <drake:member link="wrist_3_link"/>
    <drake:member link="flange"/>
    <drake:member link="tool0"/>
    <drake:ignored_collision_filter_group name="wrist"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="forearm_wrist_2">
    <drake:member link="forearm_link"/>
    <drake:member link="wrist_2_link"/>
    <drake:ignored_collision_filter_group name="forearm_wrist_2"/>
  </drake:collision_filter_group>

</robot>
