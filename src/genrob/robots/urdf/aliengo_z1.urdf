<?xml version="1.0"?>
<!--
  genrob aliengo_z1: a Unitree Z1 arm on the trunk of a Unitree Aliengo (Unitree's aliengoZ1_description),
  carrying the genrob hand. Written for genrob; every number below is upstream's.

  Upstream sources: unitreerobotics/unitree_ros d6f13aad60320ce1d60a07b82a76b5a553f2a0a9, paths inside it:
  [AZ]  robots/aliengoZ1_description/xacro/robot.xacro and const.xacro: the arm on the trunk, trunk_arm_joint at
        (arm_offset_x, 0, arm_offset_z) = (trunk_length/2 - 0.07, 0, trunk_height/2) = (0.2535, 0, 0.056), no
        rotation; the Z1 links' collision primitives (cylinders).
  [ZC]  robots/z1_description/xacro/const.xacro: Z1 masses, centres of mass, inertias; torqueMax 30 N m (joint2:
        2 x torqueMax = 60 N m, robot.xacro), velocityMax 3.1415 rad/s; joint ranges in degrees (150, 0..170,
        -165..0, 87, 77, 160); motor_diameter 0.065/2, motor_height 0.051, arm1 0.045/2 x 0.235, arm2 0.04/2 x 0.126.
  [AC]  robots/aliengo_description/xacro/const.xacro and leg.xacro: trunk 0.647 x 0.15 x 0.112 m, trunk mass and
        inertia; legs: leg_offset (+-0.2407, +-0.051), thigh_offset 0.0868, thigh / calf length 0.25, foot sphere
        radius 0.0265; leg link masses, inertias and collision primitives.
  [UC]  unitree_controller/src/body.cpp stand(): hip 0.0, thigh 0.67, calf -1.3 rad on every leg.
  Z1 joint origins also equal example-robot-data's z1.urdf (the tests compare them) and
  google-deepmind/mujoco_menagerie unitree_z1/z1.xml (same masses; Menagerie gives no actuator force limits).

  Standing trunk height (the trunk frame above the floor), from [AC] and [UC]: the hip joint is at the trunk's
  height, the foot sits 0.25 (cos 0.67 + cos(0.67 - 1.3)) below it and its sphere touches the floor:
  h = 0.25 cos(0.67) + 0.25 cos(-0.63) + 0.0265 = 0.4244622935482503 m.
  The legs are rigid at that stand pose (fixed joints with [UC]'s angles: the paper's 3-DoF base model of this
  robot; base="xy_yaw": genrob's virtual x, y, yaw). Their rotor links (0.146, 0.146, 0.132 kg per leg, [AC]) are
  not modelled. [AZ]'s Z1 gripper (gripperStator at 0.051 m along link06's x) is replaced by the genrob hand, whose
  base frame `hand` is there: hand z (approach) = link06 x, hand y (fingers) = link06 y (genrob's choice; no
  upstream figure for a Panda-type hand on the Z1). link05 has no collision in [AZ]: it gets the bounding box of
  example-robot-data's z1_description/meshes/collision/z1_Link05.STL (Unitree's mesh), rounded to 0.1 mm.
  Root link frame: on the floor under the trunk centre, z up, x forward.
-->
<robot name="aliengo_z1">
  <!-- Visual meshes (drawing only): Unitree's aliengo_description and z1_description visual meshes with aliengo.urdf's / z1.urdf's visual origins, decimated to binary STL by scripts/vendor_robot_meshes.py (z1 link01: its collision STL, the visual one is not in the snapshot read); BSD-3-Clause, meshes/aliengo/LICENSE, meshes/z1/LICENSE. -->
  <material name="aliengo_grey"><color rgba="0.32 0.33 0.35 1"/></material>
  <material name="z1_black"><color rgba="0.16 0.16 0.17 1"/></material>
  <link name="base_footprint"/>
  <!-- [AC] trunk: box 0.647 x 0.15 x 0.112, mass 11.644, centre of mass and inertia as [AC] -->
  <link name="trunk">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/trunk.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.008811 0.003839 0.000273"/><mass value="11.644"/>
      <inertia ixx="0.051944892" ixy="0.001703617" ixz="0.000235941" iyy="0.24693924" iyz="0.000119783" izz="0.270948307"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.647 0.15 0.112"/></geometry></collision>
  </link>
  <joint name="trunk_joint" type="fixed">
    <origin xyz="0 0 0.4244622935482503" rpy="0 0 0"/>  <!-- standing trunk height from [AC] + [UC], see the header -->
    <parent link="base_footprint"/><child link="trunk"/>
  </joint>

  <!-- FR leg, rigid at [UC]'s stand pose; [AC] masses, inertias (mirror signs as leg.xacro), primitives -->
  <link name="FR_hip">
    <visual><origin xyz="0 0 0" rpy="3.141592653589793 0 0"/><geometry><mesh filename="meshes/aliengo/hip.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="-0.022191 -0.015144 -0.000015"/><mass value="1.993"/>
      <inertia ixx="0.002446735" ixy="0.00059805" ixz="1.945e-06" iyy="0.003925876" iyz="-1.284e-06" izz="0.004148145"/></inertial>
    <collision><origin xyz="0 -0.083 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.046" length="0.0418"/></geometry></collision>
  </link>
  <joint name="FR_hip_joint" type="fixed">
    <origin xyz="0.2407 -0.051 0" rpy="0 0 0"/>  <!-- [AC] leg_offset; stand angle 0.0 about x -->
    <parent link="trunk"/><child link="FR_hip"/>
  </joint>
  <link name="FR_thigh">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/thigh_mirror.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="-0.005607 0.003877 -0.048199"/><mass value="0.639"/>
      <inertia ixx="0.004173855" ixy="-1.0284e-05" ixz="-0.000318874" iyy="0.004343802" iyz="-0.000109233" izz="0.000340136"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0374 0.043"/></geometry></collision>
  </link>
  <joint name="FR_thigh_joint" type="fixed">
    <origin xyz="0 -0.0868 0" rpy="0 0.67 0"/>  <!-- [AC] thigh_offset; [UC] stand angle 0.67 about y -->
    <parent link="FR_hip"/><child link="FR_thigh"/>
  </joint>
  <link name="FR_calf">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/calf.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.002781 0.000063 -0.142518"/><mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="0.000000039" ixz="0.000005757" iyy="0.002141463" iyz="-0.000000516" izz="0.000037583"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0208 0.016"/></geometry></collision>
  </link>
  <joint name="FR_calf_joint" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 -1.3 0"/>  <!-- [AC] thigh_length; [UC] stand angle -1.3 about y -->
    <parent link="FR_thigh"/><child link="FR_calf"/>
  </joint>
  <link name="FR_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.0265"/></geometry></collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>  <!-- [AC] calf_length -->
    <parent link="FR_calf"/><child link="FR_foot"/>
  </joint>

  <!-- FL leg, rigid at [UC]'s stand pose; [AC] masses, inertias (mirror signs as leg.xacro), primitives -->
  <link name="FL_hip">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/hip.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="-0.022191 0.015144 -0.000015"/><mass value="1.993"/>
      <inertia ixx="0.002446735" ixy="-0.00059805" ixz="1.945e-06" iyy="0.003925876" iyz="1.284e-06" izz="0.004148145"/></inertial>
    <collision><origin xyz="0 0.083 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.046" length="0.0418"/></geometry></collision>
  </link>
  <joint name="FL_hip_joint" type="fixed">
    <origin xyz="0.2407 0.051 0" rpy="0 0 0"/>  <!-- [AC] leg_offset; stand angle 0.0 about x -->
    <parent link="trunk"/><child link="FL_hip"/>
  </joint>
  <link name="FL_thigh">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/thigh.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="-0.005607 -0.003877 -0.048199"/><mass value="0.639"/>
      <inertia ixx="0.004173855" ixy="1.0284e-05" ixz="-0.000318874" iyy="0.004343802" iyz="0.000109233" izz="0.000340136"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0374 0.043"/></geometry></collision>
  </link>
  <joint name="FL_thigh_joint" type="fixed">
    <origin xyz="0 0.0868 0" rpy="0 0.67 0"/>  <!-- [AC] thigh_offset; [UC] stand angle 0.67 about y -->
    <parent link="FL_hip"/><child link="FL_thigh"/>
  </joint>
  <link name="FL_calf">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/calf.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.002781 0.000063 -0.142518"/><mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="0.000000039" ixz="0.000005757" iyy="0.002141463" iyz="-0.000000516" izz="0.000037583"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0208 0.016"/></geometry></collision>
  </link>
  <joint name="FL_calf_joint" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 -1.3 0"/>  <!-- [AC] thigh_length; [UC] stand angle -1.3 about y -->
    <parent link="FL_thigh"/><child link="FL_calf"/>
  </joint>
  <link name="FL_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.0265"/></geometry></collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>  <!-- [AC] calf_length -->
    <parent link="FL_calf"/><child link="FL_foot"/>
  </joint>

  <!-- RR leg, rigid at [UC]'s stand pose; [AC] masses, inertias (mirror signs as leg.xacro), primitives -->
  <link name="RR_hip">
    <visual><origin xyz="0 0 0" rpy="3.141592653589793 3.141592653589793 0"/><geometry><mesh filename="meshes/aliengo/hip.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.022191 -0.015144 -0.000015"/><mass value="1.993"/>
      <inertia ixx="0.002446735" ixy="-0.00059805" ixz="-1.945e-06" iyy="0.003925876" iyz="-1.284e-06" izz="0.004148145"/></inertial>
    <collision><origin xyz="0 -0.083 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.046" length="0.0418"/></geometry></collision>
  </link>
  <joint name="RR_hip_joint" type="fixed">
    <origin xyz="-0.2407 -0.051 0" rpy="0 0 0"/>  <!-- [AC] leg_offset; stand angle 0.0 about x -->
    <parent link="trunk"/><child link="RR_hip"/>
  </joint>
  <link name="RR_thigh">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/thigh_mirror.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="-0.005607 0.003877 -0.048199"/><mass value="0.639"/>
      <inertia ixx="0.004173855" ixy="-1.0284e-05" ixz="-0.000318874" iyy="0.004343802" iyz="-0.000109233" izz="0.000340136"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0374 0.043"/></geometry></collision>
  </link>
  <joint name="RR_thigh_joint" type="fixed">
    <origin xyz="0 -0.0868 0" rpy="0 0.67 0"/>  <!-- [AC] thigh_offset; [UC] stand angle 0.67 about y -->
    <parent link="RR_hip"/><child link="RR_thigh"/>
  </joint>
  <link name="RR_calf">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/calf.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.002781 0.000063 -0.142518"/><mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="0.000000039" ixz="0.000005757" iyy="0.002141463" iyz="-0.000000516" izz="0.000037583"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0208 0.016"/></geometry></collision>
  </link>
  <joint name="RR_calf_joint" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 -1.3 0"/>  <!-- [AC] thigh_length; [UC] stand angle -1.3 about y -->
    <parent link="RR_thigh"/><child link="RR_calf"/>
  </joint>
  <link name="RR_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.0265"/></geometry></collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>  <!-- [AC] calf_length -->
    <parent link="RR_calf"/><child link="RR_foot"/>
  </joint>

  <!-- RL leg, rigid at [UC]'s stand pose; [AC] masses, inertias (mirror signs as leg.xacro), primitives -->
  <link name="RL_hip">
    <visual><origin xyz="0 0 0" rpy="0 3.141592653589793 0"/><geometry><mesh filename="meshes/aliengo/hip.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.022191 0.015144 -0.000015"/><mass value="1.993"/>
      <inertia ixx="0.002446735" ixy="0.00059805" ixz="-1.945e-06" iyy="0.003925876" iyz="1.284e-06" izz="0.004148145"/></inertial>
    <collision><origin xyz="0 0.083 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.046" length="0.0418"/></geometry></collision>
  </link>
  <joint name="RL_hip_joint" type="fixed">
    <origin xyz="-0.2407 0.051 0" rpy="0 0 0"/>  <!-- [AC] leg_offset; stand angle 0.0 about x -->
    <parent link="trunk"/><child link="RL_hip"/>
  </joint>
  <link name="RL_thigh">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/thigh.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="-0.005607 -0.003877 -0.048199"/><mass value="0.639"/>
      <inertia ixx="0.004173855" ixy="1.0284e-05" ixz="-0.000318874" iyy="0.004343802" iyz="0.000109233" izz="0.000340136"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0374 0.043"/></geometry></collision>
  </link>
  <joint name="RL_thigh_joint" type="fixed">
    <origin xyz="0 0.0868 0" rpy="0 0.67 0"/>  <!-- [AC] thigh_offset; [UC] stand angle 0.67 about y -->
    <parent link="RL_hip"/><child link="RL_thigh"/>
  </joint>
  <link name="RL_calf">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/aliengo/calf.stl"/></geometry><material name="aliengo_grey"/></visual>
    <inertial><origin xyz="0.002781 0.000063 -0.142518"/><mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="0.000000039" ixz="0.000005757" iyy="0.002141463" iyz="-0.000000516" izz="0.000037583"/></inertial>
    <collision><origin xyz="0 0 -0.125" rpy="0 1.5707963267948966 0"/><geometry><box size="0.25 0.0208 0.016"/></geometry></collision>
  </link>
  <joint name="RL_calf_joint" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 -1.3 0"/>  <!-- [AC] thigh_length; [UC] stand angle -1.3 about y -->
    <parent link="RL_thigh"/><child link="RL_calf"/>
  </joint>
  <link name="RL_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.0265"/></geometry></collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>  <!-- [AC] calf_length -->
    <parent link="RL_calf"/><child link="RL_foot"/>
  </joint>

  <!-- [ZC] link00 inertial; collision: motor_diameter x motor_height at motor_height/2 -->
  <link name="link00">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link00.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="-0.00334984 -0.00013615 0.02495843"/><mass value="0.47247481"/>
      <inertia ixx="0.00037937" ixy="-0.00000035" ixz="-0.00001037" iyy="0.00041521" iyz="-0.00000099" izz="0.00053066"/></inertial>
    <collision><origin xyz="0 0 0.0255" rpy="0 0 0"/><geometry><cylinder radius="0.0325" length="0.051"/></geometry></collision>
  </link>
  <joint name="z1_mount_joint" type="fixed">
    <origin xyz="0.2535 0 0.056" rpy="0 0 0"/>  <!-- [AZ] trunk_arm_joint: (0.647/2 - 0.07, 0, 0.112/2) -->
    <parent link="trunk"/><child link="link00"/>
  </joint>

  <!-- [ZC] link01 inertial; collision: motor_diameter x 2 motor_height -->
  <link name="link01">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link01.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="0.00000247 -0.00025198 0.02317169"/><mass value="0.67332551"/>
      <inertia ixx="0.00128328" ixy="-0.00000006" ixz="-0.00000040" iyy="0.00071931" iyz="0.00000050" izz="0.00083936"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.0325" length="0.102"/></geometry></collision>
  </link>
  <!-- [AZ] joint1: origin, axis; [ZC] range, effort 30 N m, velocity 3.1415 rad/s -->
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0.0585" rpy="0 0 0"/>
    <parent link="link00"/><child link="link01"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="30" velocity="3.1415"/>
  </joint>

  <!-- [ZC] link02 inertial; collision: motor at joint2; arm1 at -0.045 - arm1_height/2; motor at joint3 -->
  <link name="link02">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link02.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="-0.11012601 0.00240029 0.00158266"/><mass value="1.19132258"/>
      <inertia ixx="0.00102138" ixy="0.00062358" ixz="0.00000513" iyy="0.02429457" iyz="-0.00000210" izz="0.02466114"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0325" length="0.102"/></geometry></collision>
    <collision><origin xyz="-0.1625 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.0225" length="0.235"/></geometry></collision>
    <collision><origin xyz="-0.35 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0325" length="0.051"/></geometry></collision>
  </link>
  <!-- [AZ] joint2: origin, axis; [ZC] range, effort 60 N m, velocity 3.1415 rad/s -->
  <joint name="joint2" type="revolute">
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <parent link="link01"/><child link="link02"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.9670597283903604" effort="60" velocity="3.1415"/>
  </joint>

  <!-- [ZC] link03 inertial; collision: arm2 (length arm2_height - 0.01) at 0.065 + arm2_height/2; motor at 0.065 + 0.185 - 0.059/2 -->
  <link name="link03">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link03.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="0.10609208 -0.00541815 0.03476383"/><mass value="0.83940874"/>
      <inertia ixx="0.00108061" ixy="-0.00008669" ixz="-0.00208102" iyy="0.00954238" iyz="-0.00001332" izz="0.00886621"/></inertial>
    <collision><origin xyz="0.128 0 0.055" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.02" length="0.116"/></geometry></collision>
    <collision><origin xyz="0.2205 0 0.055" rpy="0 1.5707963267948966 1.5707963267948966"/><geometry><cylinder radius="0.0325" length="0.059"/></geometry></collision>
  </link>
  <!-- [AZ] joint3: origin, axis; [ZC] range, effort 30 N m, velocity 3.1415 rad/s -->
  <joint name="joint3" type="revolute">
    <origin xyz="-0.35 0 0" rpy="0 0 0"/>
    <parent link="link02"/><child link="link03"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8797932657906435" upper="0.0" effort="30" velocity="3.1415"/>
  </joint>

  <!-- [ZC] link04 inertial; collision: motor_height + 2 x 0.008 -->
  <link name="link04">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link04.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="0.04366681 0.00364738 -0.00170192"/><mass value="0.56404563"/>
      <inertia ixx="0.00031576" ixy="0.00008130" ixz="0.00004091" iyy="0.00092996" iyz="-0.00000596" izz="0.00097912"/></inertial>
    <collision><origin xyz="0.072 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.0325" length="0.067"/></geometry></collision>
  </link>
  <!-- [AZ] joint4: origin, axis; [ZC] range, effort 30 N m, velocity 3.1415 rad/s -->
  <joint name="joint4" type="revolute">
    <origin xyz="0.218 0 0.057" rpy="0 0 0"/>
    <parent link="link03"/><child link="link04"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5184364492350666" upper="1.5184364492350666" effort="30" velocity="3.1415"/>
  </joint>

  <!-- [ZC] link05 inertial; collision: no primitive in [AZ]: bounding box of z1_Link05.STL -->
  <link name="link05">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link05.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="0.03121533 0.0 0.00646316"/><mass value="0.38938492"/>
      <inertia ixx="0.00017605" ixy="0.00000040" ixz="0.00005689" iyy="0.00055896" iyz="-0.00000013" izz="0.00053860"/></inertial>
    <collision><origin xyz="0.0092 0 0.0025" rpy="0 0 0"/><geometry><box size="0.0794 0.065 0.07"/></geometry></collision>
  </link>
  <!-- [AZ] joint5: origin, axis; [ZC] range, effort 30 N m, velocity 3.1415 rad/s -->
  <joint name="joint5" type="revolute">
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <parent link="link04"/><child link="link05"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3439035240356338" upper="1.3439035240356338" effort="30" velocity="3.1415"/>
  </joint>

  <!-- [ZC] link06 inertial; collision: motor at motor_height/2 -->
  <link name="link06">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/z1/link06.stl"/></geometry><material name="z1_black"/></visual>
    <inertial><origin xyz="0.02415690 -0.00017355 -0.00143876"/><mass value="0.28875807"/>
      <inertia ixx="0.00018328" ixy="0.00000122" ixz="0.00000054" iyy="0.00014750" iyz="0.00000008" izz="0.00014680"/></inertial>
    <collision><origin xyz="0.0255 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.0325" length="0.051"/></geometry></collision>
  </link>
  <!-- [AZ] joint6: origin, axis; [ZC] range, effort 30 N m, velocity 3.1415 rad/s -->
  <joint name="joint6" type="revolute">
    <origin xyz="0.0492 0 0" rpy="0 0 0"/>
    <parent link="link05"/><child link="link06"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="30" velocity="3.1415"/>
  </joint>

  <!-- The genrob hand is attached at `hand` by genrob (at [AZ]'s gripperStator frame, 0.051 m along link06's x);
       these frames carry no mass and no geometry. -->
  <link name="hand"/>
  <joint name="hand_joint" type="fixed">
    <origin xyz="0.051 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="link06"/><child link="hand"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="hand"/><child link="tcp"/>
  </joint>
</robot>
