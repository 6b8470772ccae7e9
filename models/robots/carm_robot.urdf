<?xml version="1.0"?>
<!--
  carm_robot: floor-mounted six-axis heavy-payload industrial arm (KUKA KR 210/240
  class, e.g. KR 210 R2700) carrying a C-arm X-ray device at its flange.
  Primitive geometry only (boxes, cylinders; collision spheres); no meshes, no package:// URIs.

  Kinematics (Brandstoetter, Angerer, Hofbaur, "An analytical solution of the
  inverse kinematics problem of industrial serial manipulators with an
  ortho-parallel basis and a spherical wrist", 2014; parameter set of the
  KR 210/240 class):
    a1 = 0.35 m   (shoulder offset along x)
    a2 = -0.041 m (elbow-to-forearm-axis offset; here the forearm roll axis sits
                   |a2| = 0.041 m ABOVE joint 3 at zero pose)
    b  = 0 m      (no lateral offset)
    c1 = 0.675 m  (base to shoulder height)
    c2 = 1.15 m   (upper arm, joint 2 to joint 3)
    c3 = 1.2 m    (joint 3 to wrist centre along the forearm; split 0.5 + 0.7
                   at the joint 4 frame)
    c4 = 0.215 m  (wrist centre to flange)
  The Brandstoetter zero (all links stacked vertically) is shifted to this
  model's zero: upper arm vertical, forearm horizontal pointing along +x.

  Zero-pose convention: at q = 0 every joint frame is aligned with base_link;
  joint axes: A1 z, A2 y, A3 y, A4 x (forearm roll), A5 y, A6 x.
  Wrist centre (link_5 origin) at q = 0: (a1 + c3, 0, c1 + c2 + |a2|)
  = (1.55, 0, 1.866); flange at (1.765, 0, 1.866) with flange +z = world +x
  (= link_6 +x, the joint 6 axis pointing away from the wrist).
  Axes 4, 5, 6 intersect at the wrist centre (spherical wrist).

  Joint position limits and maximum speeds (KUKA KR 210 R2700 class data sheet
  figures):
    A1 +/-185 deg          105 deg/s
    A2 -50 .. +85 deg      101 deg/s  (sign per this model's y axis)
    A3 -210 .. +78 deg     107 deg/s
    A4 +/-350 deg          136 deg/s
    A5 +/-125 deg          129 deg/s
    A6 +/-350 deg          206 deg/s
  No acceleration limits here (the scenario provides them). Effort values are
  nominal placeholders, not data-sheet figures. Masses/inertias are plausible
  approximations (link_1 ~400 kg ... link_6 ~10 kg, C-arm ~300 kg), not
  manufacturer data.

  C-arm (all in the flange frame F; flange z = joint 6 axis):
    isocenter   at (0.9,  0,    0.3)
    xray_source at (0.9, -0.75, 0.3)  (0.75 m before the isocenter along F's y)
    detector    at (0.9,  0.45, 0.3)  (0.45 m behind the isocenter along F's y)
    source-to-image distance 1.2 m.
  isocenter, xray_source and detector share the orientation
    R_F = [x y z] with x = F's z, y = F's x, z = F's y (beam direction, from
    source through isocenter to detector), i.e.
    rpy = "-0.78539816339744828 -1.5707963267948966 -0.78539816339744828" (computed with
    pydrake RollPitchYaw(RotationMatrix(R_F))).
  The C (radius 0.9 m, plane z_F = 0.3, centred on the isocenter) runs from the
  source side (-y of the isocenter) round the back (-x, where the mounting
  bracket from the flange meets it) to the detector side (+y).

  Collision geometry: spheres only, each covering one visual primitive or a stretch of
  it (radius ≥ the half-diagonal of the part it covers, plus half the spacing between
  neighbouring spheres), so the spheres contain every visual solid: a conservative
  cover, 1-10 cm proud of the surfaces. 86 spheres: base 1, link_1 5, link_2 7,
  link_3 5, link_4 4, link_5 2, link_6 1, C-arm 61 (mount 3, the C 26 of r 0.09 m
  every 7.2 deg on its 0.9 m arc, source 3, detector support 4, flat panel 5 x 5).
  Spheres make the search's clearance model exact and cheap (drakerelax.check.clearance:
  sphere-to-box, -cylinder and -sphere distances in numpy, the same numbers Drake's
  scene graph gives). Collision filters: Drake ignores bodies joined by a joint; the
  groups below also ignore the shoulder (base_link, link_1, link_2) and the wrist
  (link_4, link_5, link_6, flange, carm) among themselves: their covering spheres
  overlap in every one of 200 random configurations (measured), so they would always
  report contact. Everything else against everything else is checked.
-->
<robot name="carm_robot" xmlns:drake="http://drake.mit.edu">
  <material name="kuka_orange"><color rgba="1.0 0.4 0.0 1.0"/></material>
  <material name="dark_grey"><color rgba="0.2 0.2 0.2 1.0"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1.0"/></material>
  <material name="steel"><color rgba="0.6 0.6 0.62 1.0"/></material>
  <material name="carm_white"><color rgba="0.92 0.92 0.9 1.0"/></material>
  <material name="tube_grey"><color rgba="0.45 0.47 0.5 1.0"/></material>
  <material name="detector_blue"><color rgba="0.15 0.2 0.35 1.0"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="300.0"/>
      <inertia ixx="16.187500000000004" ixy="0" ixz="0" iyy="16.187500000000004" iyz="0" izz="30.375"/>
    </inertial>
    <visual name="base_foot">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.45" length="0.2"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <visual name="base_plate">
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="1.0 1.0 0.02"/></geometry>
      <material name="black"/>
    </visual>
    <collision name="base_link_sphere_00">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.47"/></geometry>
    </collision>
  </link>

  <link name="link_1">
    <inertial>
      <origin xyz="0.12 0 0.42" rpy="0 0 0"/>
      <mass value="400.0"/>
      <inertia ixx="45.0" ixy="0" ixz="0" iyy="55.0" iyz="0" izz="50.0"/>
    </inertial>
    <visual name="turret">
      <origin xyz="0 0 0.33" rpy="0 0 0"/>
      <geometry><cylinder radius="0.38" length="0.26"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="shoulder_block">
      <origin xyz="0.2 0 0.55" rpy="0 0 0"/>
      <geometry><box size="0.55 0.5 0.3"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="shoulder_housing">
      <origin xyz="0.35 0 0.675" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.25" length="0.55"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="a2_motor">
      <origin xyz="0.15 -0.3 0.55" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.12" length="0.25"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision name="link_1_sphere_00">
      <origin xyz="0 0 0.33" rpy="0 0 0"/>
      <geometry><sphere radius="0.4"/></geometry>
    </collision>
    <collision name="link_1_sphere_01">
      <origin xyz="0.2 0 0.55" rpy="0 0 0"/>
      <geometry><sphere radius="0.405"/></geometry>
    </collision>
    <collision name="link_1_sphere_02">
      <origin xyz="0.35 0.14 0.675" rpy="0 0 0"/>
      <geometry><sphere radius="0.29"/></geometry>
    </collision>
    <collision name="link_1_sphere_03">
      <origin xyz="0.35 -0.14 0.675" rpy="0 0 0"/>
      <geometry><sphere radius="0.29"/></geometry>
    </collision>
    <collision name="link_1_sphere_04">
      <origin xyz="0.15 -0.3 0.55" rpy="0 0 0"/>
      <geometry><sphere radius="0.175"/></geometry>
    </collision>
  </link>

  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.55" rpy="0 0 0"/>
      <mass value="200.0"/>
      <inertia ixx="24.08333333333333" ixy="0" ixz="0" iyy="23.541666666666668" iyz="0" izz="3.541666666666666"/>
    </inertial>
    <visual name="upper_arm">
      <origin xyz="0 0 0.575" rpy="0 0 0"/>
      <geometry><box size="0.28 0.3 0.95"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="shoulder_hub">
      <origin xyz="0 0 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.22" length="0.36"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="elbow_hub">
      <origin xyz="0 0 1.15" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.2" length="0.36"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <collision name="link_2_sphere_00">
      <origin xyz="0 -0.09 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
    </collision>
    <collision name="link_2_sphere_01">
      <origin xyz="0 0.09 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
    </collision>
    <collision name="link_2_sphere_02">
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.23"/></geometry>
    </collision>
    <collision name="link_2_sphere_03">
      <origin xyz="0 0 0.4" rpy="0 0 0"/>
      <geometry><sphere radius="0.23"/></geometry>
    </collision>
    <collision name="link_2_sphere_04">
      <origin xyz="0 0 0.6" rpy="0 0 0"/>
      <geometry><sphere radius="0.23"/></geometry>
    </collision>
    <collision name="link_2_sphere_05">
      <origin xyz="0 0 0.8" rpy="0 0 0"/>
      <geometry><sphere radius="0.23"/></geometry>
    </collision>
    <collision name="link_2_sphere_06">
      <origin xyz="0 0 0.95" rpy="0 0 0"/>
      <geometry><sphere radius="0.23"/></geometry>
    </collision>
    <collision name="link_2_sphere_07">
      <origin xyz="0 -0.09 1.15" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
    </collision>
    <collision name="link_2_sphere_08">
      <origin xyz="0 0.09 1.15" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
    </collision>
  </link>

  <link name="link_3">
    <inertial>
      <origin xyz="0.05 0 0.041" rpy="0 0 0"/>
      <mass value="150.0"/>
      <inertia ixx="3.0624999999999996" ixy="0" ixz="0" iyy="9.531250000000002" iyz="0" izz="9.531250000000002"/>
    </inertial>
    <visual name="elbow_housing">
      <origin xyz="0 0 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.2" length="0.34"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="forearm_root">
      <origin xyz="0.15 0 0.041" rpy="0 0 0"/>
      <geometry><box size="0.7 0.34 0.34"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="a4_a6_motors">
      <origin xyz="-0.3 0 0.08" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.14" length="0.2"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision name="link_3_sphere_00">
      <origin xyz="0 -0.085 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.217"/></geometry>
    </collision>
    <collision name="link_3_sphere_01">
      <origin xyz="0 0.085 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.217"/></geometry>
    </collision>
    <collision name="link_3_sphere_02">
      <origin xyz="-0.13 -0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_03">
      <origin xyz="-0.13 -0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_04">
      <origin xyz="-0.13 0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_05">
      <origin xyz="-0.13 0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_06">
      <origin xyz="0.01 -0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_07">
      <origin xyz="0.01 -0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_08">
      <origin xyz="0.01 0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_09">
      <origin xyz="0.01 0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_10">
      <origin xyz="0.15 -0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_11">
      <origin xyz="0.15 -0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_12">
      <origin xyz="0.15 0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_13">
      <origin xyz="0.15 0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_14">
      <origin xyz="0.29 -0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_15">
      <origin xyz="0.29 -0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_16">
      <origin xyz="0.29 0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_17">
      <origin xyz="0.29 0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_18">
      <origin xyz="0.43 -0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_19">
      <origin xyz="0.43 -0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_20">
      <origin xyz="0.43 0.085 -0.044" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_21">
      <origin xyz="0.43 0.085 0.126" rpy="0 0 0"/>
      <geometry><sphere radius="0.139"/></geometry>
    </collision>
    <collision name="link_3_sphere_22">
      <origin xyz="-0.3 0 0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.17"/></geometry>
    </collision>
  </link>

  <link name="link_4">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="80.0"/>
      <inertia ixx="0.676" ixy="0" ixz="0" iyy="2.738" iyz="0" izz="2.738"/>
    </inertial>
    <visual name="forearm_tube">
      <origin xyz="0.3 0 0" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.13" length="0.6"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="wrist_fork">
      <origin xyz="0.62 0 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.3 0.18"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <collision name="link_4_sphere_00">
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.165"/></geometry>
    </collision>
    <collision name="link_4_sphere_01">
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.165"/></geometry>
    </collision>
    <collision name="link_4_sphere_02">
      <origin xyz="0.45 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.165"/></geometry>
    </collision>
    <collision name="link_4_sphere_03">
      <origin xyz="0.62 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.195"/></geometry>
    </collision>
  </link>

  <link name="link_5">
    <inertial>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <mass value="30.0"/>
      <inertia ixx="0.35" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.35"/>
    </inertial>
    <visual name="wrist_hub">
      <origin xyz="0 0 0" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.1" length="0.24"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <visual name="wrist_nose">
      <origin xyz="0.1 0 0" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.09" length="0.2"/></geometry>
      <material name="kuka_orange"/>
    </visual>
    <collision name="link_5_sphere_00">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.156"/></geometry>
    </collision>
    <collision name="link_5_sphere_01">
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.135"/></geometry>
    </collision>
  </link>

  <link name="link_6">
    <inertial>
      <origin xyz="-0.02 0 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.026333333333333337" iyz="0" izz="0.026333333333333337"/>
    </inertial>
    <visual name="flange_disc">
      <origin xyz="-0.02 0 0" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
      <material name="steel"/>
    </visual>
    <collision name="link_6_sphere_00">
      <origin xyz="-0.02 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.105"/></geometry>
    </collision>
  </link>

  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <!-- -185 .. +185 deg, 105 deg/s -->
    <limit lower="-3.228859" upper="3.228859" velocity="1.832596" effort="20000"/>
  </joint>

  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.35 0 0.675" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <!-- -50 .. +85 deg, 101 deg/s -->
    <limit lower="-0.872665" upper="1.483530" velocity="1.762783" effort="20000"/>
  </joint>

  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 1.15" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <!-- -210 .. +78 deg, 107 deg/s -->
    <limit lower="-3.665191" upper="1.361357" velocity="1.867502" effort="15000"/>
  </joint>

  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.5 0 0.041" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
    <!-- -350 .. +350 deg, 136 deg/s -->
    <limit lower="-6.108652" upper="6.108652" velocity="2.373648" effort="3000"/>
  </joint>

  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.7 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <!-- -125 .. +125 deg, 129 deg/s -->
    <limit lower="-2.181662" upper="2.181662" velocity="2.251475" effort="3000"/>
  </joint>

  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.215 0 0" rpy="0 0 0"/>
    <axis xyz="1.0 0 0"/>
    <!-- -350 .. +350 deg, 206 deg/s -->
    <limit lower="-6.108652" upper="6.108652" velocity="3.595378" effort="1500"/>
  </joint>

  <!-- Flange frame F: +z = link_6 +x (joint 6 axis, pointing away from the wrist). -->
  <link name="flange"/>
  <joint name="joint_flange" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>

  <!-- C-arm body, expressed in the flange frame F (fixed joint with identity pose). -->
  <link name="carm">
    <inertial>
      <origin xyz="0.45 0 0.3" rpy="0 0 0"/>
      <mass value="300.0"/>
      <inertia ixx="70.0" ixy="0" ixz="0" iyy="45.0" iyz="0" izz="100.0"/>
    </inertial>
    <visual name="mount_plate">
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.04"/></geometry>
      <material name="steel"/>
    </visual>
    <visual name="bracket">
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><box size="0.16 0.2 0.24"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="rail_carriage">
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.14 0.35 0.16"/></geometry>
      <material name="tube_grey"/>
    </visual>
    <visual name="c_arc_00">
      <origin xyz="0.782526 0.8923 0.3" rpy="0 0 3.272492"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_01">
      <origin xyz="0.555585 0.831492 0.3" rpy="0 0 3.534292"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_02">
      <origin xyz="0.352115 0.714018 0.3" rpy="0 0 3.796091"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_03">
      <origin xyz="0.185982 0.547885 0.3" rpy="0 0 4.057891"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_04">
      <origin xyz="0.068508 0.344415 0.3" rpy="0 0 4.31969"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_05">
      <origin xyz="0.0077 0.117474 0.3" rpy="0 0 4.581489"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_06">
      <origin xyz="0.0077 -0.117474 0.3" rpy="0 0 4.843289"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_07">
      <origin xyz="0.068508 -0.344415 0.3" rpy="0 0 5.105088"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_08">
      <origin xyz="0.185982 -0.547885 0.3" rpy="0 0 5.366887"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_09">
      <origin xyz="0.352115 -0.714018 0.3" rpy="0 0 5.628687"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_10">
      <origin xyz="0.555585 -0.831492 0.3" rpy="0 0 5.890486"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="c_arc_11">
      <origin xyz="0.782526 -0.8923 0.3" rpy="0 0 6.152286"/>
      <geometry><box size="0.254947 0.07 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="source_arm">
      <origin xyz="0.9 -0.86 0.3" rpy="0 0 0"/>
      <geometry><box size="0.12 0.1 0.12"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="xray_tube_housing">
      <origin xyz="0.9 -0.8 0.3" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.11" length="0.2"/></geometry>
      <material name="tube_grey"/>
    </visual>
    <visual name="collimator">
      <origin xyz="0.9 -0.67 0.3" rpy="0 0 0"/>
      <geometry><box size="0.14 0.06 0.14"/></geometry>
      <material name="tube_grey"/>
    </visual>
    <visual name="detector_support">
      <origin xyz="0.9 0.69 0.3" rpy="0 0 0"/>
      <geometry><box size="0.1 0.42 0.1"/></geometry>
      <material name="carm_white"/>
    </visual>
    <visual name="flat_panel_detector">
      <origin xyz="0.9 0.48 0.3" rpy="0 0 0"/>
      <geometry><box size="0.45 0.06 0.45"/></geometry>
      <material name="detector_blue"/>
    </visual>
    <collision name="carm_sphere_00">
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><sphere radius="0.13"/></geometry>
    </collision>
    <collision name="carm_sphere_01">
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><sphere radius="0.17"/></geometry>
    </collision>
    <collision name="carm_sphere_02">
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.205"/></geometry>
    </collision>
    <collision name="carm_sphere_03">
      <origin xyz="0.9 0.9 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_04">
      <origin xyz="0.7872 0.892903 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_05">
      <origin xyz="0.676179 0.871725 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_06">
      <origin xyz="0.568688 0.836799 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_07">
      <origin xyz="0.466422 0.788676 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_08">
      <origin xyz="0.370993 0.728115 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_09">
      <origin xyz="0.283908 0.656072 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_10">
      <origin xyz="0.206538 0.573682 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_11">
      <origin xyz="0.140105 0.482244 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_12">
      <origin xyz="0.0856557 0.383201 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_13">
      <origin xyz="0.0440491 0.278115 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_14">
      <origin xyz="0.0159415 0.168643 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_15">
      <origin xyz="0.00177594 0.0565115 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_16">
      <origin xyz="0.00177594 -0.0565115 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_17">
      <origin xyz="0.0159415 -0.168643 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_18">
      <origin xyz="0.0440491 -0.278115 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_19">
      <origin xyz="0.0856557 -0.383201 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_20">
      <origin xyz="0.140105 -0.482244 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_21">
      <origin xyz="0.206538 -0.573682 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_22">
      <origin xyz="0.283908 -0.656072 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_23">
      <origin xyz="0.370993 -0.728115 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_24">
      <origin xyz="0.466422 -0.788676 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_25">
      <origin xyz="0.568688 -0.836799 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_26">
      <origin xyz="0.676179 -0.871725 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_27">
      <origin xyz="0.7872 -0.892903 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_28">
      <origin xyz="0.9 -0.9 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_29">
      <origin xyz="0.9 -0.86 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
    </collision>
    <collision name="carm_sphere_30">
      <origin xyz="0.9 -0.8 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.15"/></geometry>
    </collision>
    <collision name="carm_sphere_31">
      <origin xyz="0.9 -0.67 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.105"/></geometry>
    </collision>
    <collision name="carm_sphere_32">
      <origin xyz="0.9 0.53 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_33">
      <origin xyz="0.9 0.64 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_34">
      <origin xyz="0.9 0.75 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_35">
      <origin xyz="0.9 0.86 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="carm_sphere_36">
      <origin xyz="0.72 0.48 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_37">
      <origin xyz="0.72 0.48 0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_38">
      <origin xyz="0.72 0.48 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_39">
      <origin xyz="0.72 0.48 0.39" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_40">
      <origin xyz="0.72 0.48 0.48" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_41">
      <origin xyz="0.81 0.48 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_42">
      <origin xyz="0.81 0.48 0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_43">
      <origin xyz="0.81 0.48 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_44">
      <origin xyz="0.81 0.48 0.39" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_45">
      <origin xyz="0.81 0.48 0.48" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_46">
      <origin xyz="0.9 0.48 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_47">
      <origin xyz="0.9 0.48 0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_48">
      <origin xyz="0.9 0.48 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_49">
      <origin xyz="0.9 0.48 0.39" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_50">
      <origin xyz="0.9 0.48 0.48" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_51">
      <origin xyz="0.99 0.48 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_52">
      <origin xyz="0.99 0.48 0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_53">
      <origin xyz="0.99 0.48 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_54">
      <origin xyz="0.99 0.48 0.39" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_55">
      <origin xyz="0.99 0.48 0.48" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_56">
      <origin xyz="1.08 0.48 0.12" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_57">
      <origin xyz="1.08 0.48 0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_58">
      <origin xyz="1.08 0.48 0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_59">
      <origin xyz="1.08 0.48 0.39" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
    <collision name="carm_sphere_60">
      <origin xyz="1.08 0.48 0.48" rpy="0 0 0"/>
      <geometry><sphere radius="0.071"/></geometry>
    </collision>
  </link>
  <joint name="joint_carm" type="fixed">
    <parent link="flange"/>
    <child link="carm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- isocenter of the C-arm; z axis = beam direction (F's y), x axis = F's z. -->
  <link name="isocenter"/>
  <joint name="joint_isocenter" type="fixed">
    <parent link="flange"/>
    <child link="isocenter"/>
    <origin xyz="0.9 0 0.3" rpy="-0.78539816339744828 -1.5707963267948966 -0.78539816339744828"/>
  </joint>

  <!-- X-ray focal spot, 0.75 m before the isocenter; z axis = beam direction (F's y), x axis = F's z. -->
  <link name="xray_source"/>
  <joint name="joint_xray_source" type="fixed">
    <parent link="flange"/>
    <child link="xray_source"/>
    <origin xyz="0.9 -0.75 0.3" rpy="-0.78539816339744828 -1.5707963267948966 -0.78539816339744828"/>
  </joint>

  <!-- detector centre, 0.45 m behind the isocenter; z axis = beam direction (F's y), x axis = F's z. -->
  <link name="detector"/>
  <joint name="joint_detector" type="fixed">
    <parent link="flange"/>
    <child link="detector"/>
    <origin xyz="0.9 0.45 0.3" rpy="-0.78539816339744828 -1.5707963267948966 -0.78539816339744828"/>
  </joint>

  <!-- Collision filters (see the collision-geometry note at the top of this file). -->
  <drake:collision_filter_group name="shoulder">
    <drake:member link="base_link"/>
    <drake:member link="link_1"/>
    <drake:member link="link_2"/>
    <drake:ignored_collision_filter_group name="shoulder"/>
  </drake:collision_filter_group>
  <drake:collision_filter_group name="wrist">
    <drake:member link="link_4"/>
    <drake:member link="link_5"/>
    <drake:member link="link_6"/>
    <drake:member link="flange"/>
    <drake:member link="carm"/>
    <drake:ignored_collision_filter_group name="wrist"/>
  </drake:collision_filter_group>

</robot>
