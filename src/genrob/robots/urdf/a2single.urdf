<?xml version="1.0"?>
<!--
  genrob a2single: ManiSkill's mobile_panda_single_arm ("A2Single" in the paper), a mobile base with a lifting body
  and one Franka Panda arm, carrying the genrob hand. Written for genrob; every number below is upstream's.

  Upstream sources (read at these commits; file paths are inside each repository):
  [MS]  haosulab/ManiSkill b08d7d5f1394c89bed49f7192a610a3bf5022f9e mani_skill/assets/robots/panda/mobile_panda_single_arm.urdf
  [MS2] haosulab/ManiSkill 9d6baa5e1c147dd1b132c92bd45d5db73410b325 (ManiSkill2) mani_skill2/agents/configs/mobile_panda/defaults.py
        (MobilePandaDualArmDefaultConfig, inherited by MobilePandaSingleArmDefaultConfig): base_pd_joint_vel
        lower/upper (-0.5, -0.5, -3.14, -0.5) .. (0.5, 0.5, 3.14, 0.5) for (x, y, yaw, lift), force_limit 500,
        damping 1000; arm stiffness 1e3, damping 1e2, force_limit 100.
  [MJ]  google-deepmind/mujoco_menagerie 1b428b08bb26ca6024e7b21e8ff21a59f847eb87 franka_emika_panda/panda.xml
        (same Panda masses and inertias as [MS]; actuator forcerange 87 N m for joints 1-4, 12 N m for 5-7).
  [ERD] example-robot-data (PyPI, the project's test extra) robots/panda_description/meshes/collision/linkN.stl:
        Franka's collision meshes (the same files [MS] names as franka_description/meshes/collision/linkN.stl).

  Structure. [MS] chains root -x-> -y-> -yaw-> mobile_base -lift-> adjustable_body -fixed-> body_base_link -fixed
  (z 0.1315)-> body_link -right_panda_joint1-> right_panda_link1 ... The base x, y, yaw and the lift
  (linear_actuator_height, 0 .. 1.6 m) are genrob's virtual base joints (base="xyz_yaw": x, y, z, yaw; z and yaw
  commute, so the order differs harmlessly from [MS]); see genrob.robots.registry. This file's root link
  base_link is [MS]'s adjustable_body (the frame after the lift). Joint and link names drop [MS]'s "right_".
  [MS]'s right_panda_joint1 origin IS the joint-1 frame: the arm has no link0 and no 0.333 m offset after it.
  panda_link0 below is a frame only (no mass, no geometry) placed 0.333 m back along joint 1's axis, so that
  panda_link0 -> tcp is exactly Franka's arm (the tests compare it against example-robot-data's panda.urdf); the
  product of panda_mount_joint and panda_joint1's origins equals [MS]'s right_panda_joint1 origin.

  Collision shapes: [MS]'s adjustable_body box is a primitive upstream and is copied. Everything else upstream is a
  mesh: the Panda links get the axis-aligned bounding box of [ERD]'s linkN.stl in the link frame (rule: one box
  per mesh, numbers rounded to 0.1 mm); the Sciurus17 body meshes ([MS] body_base_link, body_link) are not in any
  repository we could read, so they get the uniform-density box with the link's upstream mass and principal
  moments, at its centre of mass (rule: edge_i = sqrt(6 (I_j + I_k - I_i) / m), products of inertia ignored).

  The hand: the Panda hand and fingers of [MS] are replaced by the genrob hand (same Panda hand geometry, drawn and
  simulated by genrob itself, with its own mass); the links hand and tcp are frames only. [MS]'s hand frame is
  the flange rotated -pi/4 about z; its TCP (right_panda_hand_tcp) is 0.1034 m along the hand's z.
  Root link frame: on the floor under the body's yaw axis, z up, raised by the lift.
-->
<robot name="a2single">
  <!-- Visual meshes (drawing only; collision and mass stay the primitives and inertials below): Franka's FER visual meshes, link frames as franka_description's franka_arm.xacro (no visual origin), decimated to binary STL by scripts/vendor_robot_meshes.py; Apache-2.0, meshes/panda/LICENSE. -->
  <material name="panda_white"><color rgba="0.92 0.92 0.92 1"/></material>
  <!-- [MS] adjustable_body: mass 10, inertia (0.04, 0.04, 0.02) at its origin; collision box 0.3 x 0.2 x 1.6 m
       centred 0.8 m below the link (the column under the body, moving with the lift). -->
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="10"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.02"/></inertial>
    <collision><origin xyz="0 0 -0.8"/><geometry><box size="0.3 0.2 1.6"/></geometry></collision>
  </link>
  <!-- [MS] body_base_link (fixed_joint_to_body_base, identity): inertial as upstream; collision: equivalent-inertia
       box (no readable upstream primitive, rule in the header). -->
  <link name="body_base_link">
    <inertial><origin xyz="-0.024012 0.000139 0.059566"/><mass value="1.722937"/>
      <inertia ixx="0.006398092663" ixy="-0.000006808969" ixz="-0.00033150904" iyy="0.007611664357"
               iyz="0.000002026354" izz="0.006331936461"/></inertial>
    <collision><origin xyz="-0.024012 0.000139 0.059566"/><geometry><box size="0.1621 0.1335 0.1635"/></geometry></collision>
  </link>
  <joint name="body_base_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>  <!-- [MS] fixed_joint_to_body_base -->
    <parent link="base_link"/><child link="body_base_link"/>
  </joint>
  <!-- [MS] body_link: inertial as upstream; collision: equivalent-inertia box (rule in the header). -->
  <link name="body_link">
    <inertial><origin xyz="0.05711 0.000372 0.238229"/><mass value="1.482929"/>
      <inertia ixx="0.01560103158" ixy="-0.000015890903" ixz="-0.003805596494" iyy="0.0139697345"
               iyz="-0.000020695221" izz="0.008327993097"/></inertial>
    <collision><origin xyz="0.05711 0.000372 0.238229"/><geometry><box size="0.1646 0.2007 0.2932"/></geometry></collision>
  </link>
  <joint name="body_joint" type="fixed">
    <origin xyz="0 0 0.1315" rpy="0 0 0"/>  <!-- [MS] waist_yaw_joint (fixed there): body 0.1315 m above the body base -->
    <parent link="body_base_link"/><child link="body_link"/>
  </joint>

  <!-- Frame only: [MS] right_panda_joint1 origin (0.08083, -0.3012, 0.2885) rpy (1.57079, 0, 0) from body_link,
       moved 0.333 m back along that frame's z (-> (0.08083, -0.3012 + 0.333 sin 1.57079, 0.2885 - 0.333 cos 1.57079));
       panda_joint1 adds the 0.333 m again. rpy 1.57079 is [MS]'s literal (not pi/2). -->
  <link name="panda_link0"/>
  <joint name="panda_mount_joint" type="fixed">
    <origin xyz="0.08083 0.03179999999333527 0.2884978931772994" rpy="1.57079 0 0"/>
    <parent link="body_link"/><child link="panda_link0"/>
  </joint>

  <!-- inertial: [MS] right_panda_link1 (= [MJ] link1); collision: bounding box of [ERD] link1.stl -->
  <link name="panda_link1">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link1.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="0.003875 0.002081 -0.04762"/><mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/></inertial>
    <collision><origin xyz="0.0001 -0.0371 -0.0685"/><geometry><box size="0.1101 0.1846 0.247"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint1: origin (with panda_mount_joint), axis, limits, effort 87 N m (= [MJ] forcerange), velocity 2.175 rad/s -->
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/><child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>

  <!-- inertial: [MS] right_panda_link2 (= [MJ] link2); collision: bounding box of [ERD] link2.stl -->
  <link name="panda_link2">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link2.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="-0.003141 -0.02872 0.003495"/><mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/></inertial>
    <collision><origin xyz="-0.0001 -0.0694 0.0372"/><geometry><box size="0.1101 0.2492 0.1846"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint2: origin, axis, limits, effort 87 N m (= [MJ] forcerange), velocity 2.175 rad/s -->
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link1"/><child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>

  <!-- inertial: [MS] right_panda_link3 (= [MJ] link3); collision: bounding box of [ERD] link3.stl -->
  <link name="panda_link3">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link3.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="0.027518 0.039252 -0.066502"/><mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/></inertial>
    <collision><origin xyz="0.0415 0.0281 -0.0329"/><geometry><box size="0.1922 0.1661 0.1762"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint3: origin, axis, limits, effort 87 N m (= [MJ] forcerange), velocity 2.175 rad/s -->
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link2"/><child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>

  <!-- inertial: [MS] right_panda_link4 (= [MJ] link4); collision: bounding box of [ERD] link4.stl -->
  <link name="panda_link4">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link4.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="-0.05317 0.104419 0.027454"/><mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/></inertial>
    <collision><origin xyz="-0.0412 0.0344 0.0279"/><geometry><box size="0.1927 0.1792 0.1663"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint4: origin, axis, limits, effort 87 N m (= [MJ] forcerange), velocity 2.175 rad/s -->
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link3"/><child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>

  <!-- inertial: [MS] right_panda_link5 (= [MJ] link5); collision: bounding box of [ERD] link5.stl -->
  <link name="panda_link5">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link5.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="-0.011953 0.041065 -0.038437"/><mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/></inertial>
    <collision><origin xyz="0 0.0374 -0.1062"/><geometry><box size="0.1101 0.185 0.3167"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint5: origin, axis, limits, effort 12 N m (= [MJ] forcerange), velocity 2.61 rad/s -->
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link4"/><child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>

  <!-- inertial: [MS] right_panda_link6 (= [MJ] link6); collision: bounding box of [ERD] link6.stl -->
  <link name="panda_link6">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link6.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="0.060149 -0.014117 -0.010517"/><mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/></inertial>
    <collision><origin xyz="0.0421 0.0151 0.0062"/><geometry><box size="0.1802 0.1331 0.1003"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint6: origin, axis, limits, effort 12 N m (= [MJ] forcerange), velocity 2.61 rad/s -->
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link5"/><child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>

  <!-- inertial: [MS] right_panda_link7 (= [MJ] link7); collision: bounding box of [ERD] link7.stl -->
  <link name="panda_link7">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/panda/link7.stl"/></geometry><material name="panda_white"/></visual>
    <inertial><origin xyz="0.010517 -0.004252 0.061597"/><mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/></inertial>
    <collision><origin xyz="0.0186 0.0186 0.0794"/><geometry><box size="0.1253 0.1252 0.0548"/></geometry></collision>
  </link>
  <!-- [MS] right_panda_joint7: origin, axis, limits, effort 12 N m (= [MJ] forcerange), velocity 2.61 rad/s -->
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link6"/><child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>

  <link name="panda_link8"/>
  <joint name="panda_flange_joint" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/>  <!-- [MS] right_panda_joint8 -->
    <parent link="panda_link7"/><child link="panda_link8"/>
  </joint>

  <!-- The genrob hand (Panda hand geometry, its own mass and fingers) is attached at `hand` by genrob; the frames
       below carry no mass and no geometry. -->
  <link name="hand"/>
  <joint name="hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>  <!-- [MS] right_panda_hand_joint -->
    <parent link="panda_link8"/><child link="hand"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>  <!-- [MS] right_panda_hand_tcp_joint -->
    <parent link="hand"/><child link="tcp"/>
  </joint>
</robot>
