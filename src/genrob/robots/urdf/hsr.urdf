<?xml version="1.0"?>
<!--
  genrob hsr: Toyota HSR-B (hsrb4s) with its 5-DoF arm on its omnidirectional base, carrying the genrob hand.
  Written for genrob; every number below is upstream's.

  Upstream sources (read at these commits; file paths are inside each repository):
  [HD]  hsr-project/hsrb_description 90d003ff2a9dce6b1c6eda374da93e151ec463cb robots/hsrb4s.urdf (the expanded
        xacro of urdf/*_v*/*.urdf.xacro): joint origins, axes, limits, efforts, velocities; link inertials.
  [HM]  hsr-project/hsrb_moveit_config 7239a16c13eb6468dc76a451e84c530c68d588a5 config/joint_limits.yaml:
        max_velocity arm_lift 0.2, arm_flex 1.2, arm_roll 2, wrist_flex 1.5, wrist_roll 1.5 (= [HD]); base
        odom_x / odom_y 0.2 m/s, odom_t 1.0 rad/s (used for genrob's virtual base, genrob.robots.registry).
  [HS]  hsr-project/hsrb_meshes e87f74d93cff92923f154f49f065351621d90e51 meshes/*/*.stl: the collision meshes
        [HD] names (package://hsrb_meshes/meshes/...).

  Structure. [HD]: base_footprint -fixed-> base_link; arm_lift_joint (prismatic) from base_link; arm_flex,
  arm_roll, wrist_flex, wrist_roll (child wrist_ft_sensor_mount_link, then the F/T sensor frames whose two
  joints cancel: wrist_ft_sensor_frame_joint (0, 0, 0.0735) rpy (pi, 0, 0) and wrist_ft_sensor_frame_inverse_joint
  (0, 0, 0.0735) rpy (-pi, 0, 0), so wrist_roll_link is the wrist_roll_joint frame); hand_palm_link. Here the
  sensor frames are folded away (their 0.01 kg dummy masses dropped) and wrist_roll_joint's child is
  wrist_roll_link. The arm points straight up at q = 0. The base x, y and yaw are genrob's virtual base joints
  (base="xy_yaw"); [HD]'s wheel and caster joints are not modelled (base_roll_link is fixed at 0, the wheels'
  0.2 kg each are dropped). torso_lift_joint follows the arm lift at half its travel ([HD] mimic multiplier 0.5):
  it is kept as that mimic joint; the head joints are fixed at 0 (genrob never moves the head; [HD]:
  head_pan [-3.84, 1.75], head_tilt [-1.57, 0.52], both 1.0 rad/s, 100 N m).

  Collision shapes: [HD]'s primitive (wrist_flex_link cylinder) is copied. Every other link is a mesh in [HD]:
  each gets the axis-aligned bounding box of its [HS] collision mesh in the link frame (rule: one box per mesh,
  rounded to 0.1 mm), except base.stl, a convex hull of the disk-shaped base, the front range-sensor bump and
  the column behind the arm, which gets one primitive per part: a cylinder of the disk vertices' (z < 0.15 m)
  largest radius over their z span; a box bounding the column's top vertices (z > 0.5 m) in x and y, from the
  disk's top to the mesh's top; a box bounding the bump's vertices (0.15 m < z < 0.3 m).
  Inertia: [HD]'s arm_flex_link ixx is 7.528, which violates the triangle inequality (ixx <= iyy + izz =
  0.00865) and is rejected by MuJoCo; 0.007528 (read as a unit slip, 1e-3) is used instead.

  The hand: genrob's hand (Panda hand geometry, its own mass and fingers) replaces the HSR gripper beyond the
  palm: its base frame `hand` is hand_palm_link (z along the palm's z); the links hand and tcp are frames only.
  genrob's TCP is 0.1034 m along the hand's z (the Panda hand's TCP).
  Root link frame: on the floor under the base centre, z up.
-->
<robot name="hsr">
  <link name="base_footprint"/>
  <!-- [HD] base_link: inertial; collision from [HS] base_v2/base.stl (rule in the header): the disk
       (z 0.0116 .. 0.1421, r 0.2186), the column behind the arm, the range-sensor bump in front. -->
  <link name="base_link">
    <inertial><origin xyz="-0.025978 -0.005498 0.17633"/><mass value="50.0"/>
      <inertia ixx="0.3742" ixy="0.000434172172" ixz="0.03088" iyy="0.3436" iyz="0.01775" izz="0.1509"/></inertial>
    <collision><origin xyz="0 0 0.07685"/><geometry><cylinder radius="0.2186" length="0.1305"/></geometry></collision>
    <collision><origin xyz="-0.0743 0.0011 0.42355"/><geometry><box size="0.225 0.3708 0.5629"/></geometry></collision>
    <collision><origin xyz="0.1342 0.0004 0.1862"/><geometry><box size="0.1488 0.097 0.0646"/></geometry></collision>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>  <!-- [HD] base_footprint_joint -->
    <parent link="base_footprint"/><child link="base_link"/>
  </joint>
  <!-- [HD] base_roll_link (the drive unit; base_roll_joint is continuous upstream, fixed at 0 here): inertial only. -->
  <link name="base_roll_link">
    <inertial><origin xyz="-0.019482 0.002191 0.071013"/><mass value="10.239419"/>
      <inertia ixx="0.07671" ixy="-0.01005" ixz="0.001749" iyy="0.09057" iyz="0.001549" izz="0.145"/></inertial>
  </link>
  <joint name="base_roll_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>  <!-- [HD] base_roll_joint origin -->
    <parent link="base_link"/><child link="base_roll_link"/>
  </joint>

  <!-- [HD] torso_lift_link: inertial; collision: bounding box of [HS] torso_v0/torso.stl -->
  <link name="torso_lift_link">
    <inertial><origin xyz="-0.051142 0.003454 -0.2905"/><mass value="3.420779"/>
      <inertia ixx="0.1045" ixy="-0.000460884801" ixz="0.000101130383" iyy="0.105" iyz="0.002941" izz="0.01284"/></inertial>
    <collision><origin xyz="-0.0385 0 -0.3163"/><geometry><box size="0.1539 0.1379 0.5543"/></geometry></collision>
  </link>
  <!-- [HD] torso_lift_joint: origin (0, 0, 0.752), +z, 0 .. 0.345 m, 300 N, 0.1 m/s, mimic arm_lift_joint x 0.5 -->
  <joint name="torso_lift_joint" type="prismatic">
    <origin xyz="0 0 0.752" rpy="0 0 0"/>
    <parent link="base_link"/><child link="torso_lift_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.345" effort="300" velocity="0.1"/>
    <mimic joint="arm_lift_joint" multiplier="0.5" offset="0"/>
  </joint>
  <!-- [HD] head_pan_link: inertial; collision: bounding box of [HS] head_v1/head_pan.stl -->
  <link name="head_pan_link">
    <inertial><origin xyz="0.001724 -0.001969 -0.028886"/><mass value="0.571903"/>
      <inertia ixx="0.0009711421" ixy="0.00006179487" ixz="-0.000113923121" iyy="0.00065335493"
               iyz="0.000069036305" izz="0.000765202576"/></inertial>
    <collision><origin xyz="-0.0071 0.0001 -0.0124"/><geometry><box size="0.1048 0.1231 0.0753"/></geometry></collision>
  </link>
  <joint name="head_pan_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>  <!-- [HD] head_pan_joint origin (revolute upstream, fixed at 0 here) -->
    <parent link="torso_lift_link"/><child link="head_pan_link"/>
  </joint>
  <!-- [HD] head_tilt_link: inertial; collision: bounding box of [HS] head_v1/head.stl (tablet.stl lies inside it) -->
  <link name="head_tilt_link">
    <inertial><origin xyz="-0.055376 -0.002436 0.117733"/><mass value="2.123802"/>
      <inertia ixx="0.01941" ixy="-0.000138091054" ixz="0.005035" iyy="0.01498" iyz="0.000087492537" izz="0.01167"/></inertial>
    <collision><origin xyz="-0.0529 0.0008 0.1118"/><geometry><box size="0.1943 0.2178 0.2761"/></geometry></collision>
  </link>
  <joint name="head_tilt_joint" type="fixed">
    <origin xyz="0.02 0 0" rpy="0 0 0"/>  <!-- [HD] head_tilt_joint origin (revolute upstream, fixed at 0 here) -->
    <parent link="head_pan_link"/><child link="head_tilt_link"/>
  </joint>

  <!-- [HD] arm_lift_link: inertial; collision: bounding box of [HS] arm_v0/shoulder.stl -->
  <link name="arm_lift_link">
    <inertial><origin xyz="0.051549 0.042438 -0.064145"/><mass value="1.275819"/>
      <inertia ixx="0.004633" ixy="0.000475272668" ixz="-0.002403" iyy="0.008065" iyz="-0.000100268629" izz="0.007672"/></inertial>
    <collision><origin xyz="0.1122 0.0342 -0.0515"/><geometry><box size="0.1303 0.218 0.1764"/></geometry></collision>
  </link>
  <!-- [HD] arm_lift_joint: (0, 0, 0.340) from base_link, +z, 0 .. 0.69 m, 300 N, 0.2 m/s (= [HM]) -->
  <joint name="arm_lift_joint" type="prismatic">
    <origin xyz="0 0 0.340" rpy="0 0 0"/>
    <parent link="base_link"/><child link="arm_lift_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.69" effort="300" velocity="0.2"/>
  </joint>

  <!-- [HD] arm_flex_link: inertial (ixx: see the header); collision: bounding box of [HS] arm_v0/arm_flex.stl -->
  <link name="arm_flex_link">
    <inertial><origin xyz="0.000632 0.006404 0.118529"/><mass value="1.339295"/>
      <inertia ixx="0.007528" ixy="-0.000020284207" ixz="-0.000022947194" iyy="0.007102" iyz="-0.000091796075" izz="0.001552"/></inertial>
    <collision><origin xyz="-0.0007 0.0082 0.0997"/><geometry><box size="0.0763 0.1146 0.2725"/></geometry></collision>
  </link>
  <!-- [HD] arm_flex_joint: (0.141, 0.078, 0), axis -y, [-2.62, 0], 100 N m, 1.2 rad/s (= [HM]) -->
  <joint name="arm_flex_joint" type="revolute">
    <origin xyz="0.141 0.078 0" rpy="0 0 0"/>
    <parent link="arm_lift_link"/><child link="arm_flex_link"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.62" upper="0" effort="100" velocity="1.2"/>
  </joint>

  <!-- [HD] arm_roll_link: inertial; collision: bounding box of [HS] arm_v0/arm_roll.stl -->
  <link name="arm_roll_link">
    <inertial><origin xyz="-0.006927 0.002039 -0.064837"/><mass value="0.247936"/>
      <inertia ixx="0.004267" ixy="-0.000018322199" ixz="0.000017984455" iyy="0.000780923828" iyz="-0.00001392334" izz="0.00412"/></inertial>
    <collision><origin xyz="-0.0058 0.0054 -0.04"/><geometry><box size="0.0757 0.1087 0.136"/></geometry></collision>
  </link>
  <!-- [HD] arm_roll_joint: (0.005, 0, 0.345), +z, [-2.09, 3.84], 100 N m, 2.0 rad/s (= [HM]) -->
  <joint name="arm_roll_joint" type="revolute">
    <origin xyz="0.005 0 0.345" rpy="0 0 0"/>
    <parent link="arm_flex_link"/><child link="arm_roll_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="3.84" effort="100" velocity="2.0"/>
  </joint>

  <!-- [HD] wrist_flex_link: inertial; collision: [HD]'s own cylinder (r 0.017, length 0.04 at z 0.03) -->
  <link name="wrist_flex_link">
    <inertial><origin xyz="0.000131 -0.003929 0.00217"/><mass value="0.681225"/>
      <inertia ixx="0.000074353558" ixy="0.000000494515" ixz="0.000000022937" iyy="0.000038432887"
               iyz="-0.00000255576" izz="0.000064680918"/></inertial>
    <collision><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.017" length="0.04"/></geometry></collision>
  </link>
  <!-- [HD] wrist_flex_joint: (0, 0, 0), axis -y, [-1.92, 1.22], 100 N m, 1.5 rad/s (= [HM]) -->
  <joint name="wrist_flex_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="arm_roll_link"/><child link="wrist_flex_link"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.92" upper="1.22" effort="100" velocity="1.5"/>
  </joint>

  <!-- [HD] wrist_roll_link: inertial; collision: bounding box of [HS] wrist_v0/wrist_roll.stl -->
  <link name="wrist_roll_link">
    <inertial><origin xyz="-0.001416 -0.001547 0.081689"/><mass value="0.761692"/>
      <inertia ixx="0.000805633819" ixy="-0.000014431758" ixz="0.000028204659" iyy="0.000768077165"
               iyz="0.000022460226" izz="0.000453406611"/></inertial>
    <collision><origin xyz="-0.0079 0 0.0941"/><geometry><box size="0.0787 0.1012 0.0922"/></geometry></collision>
  </link>
  <!-- [HD] wrist_roll_joint: (0, 0, 0), +z, [-1.92, 3.67], 100 N m, 1.5 rad/s (= [HM]) -->
  <joint name="wrist_roll_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="wrist_flex_link"/><child link="wrist_roll_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.92" upper="3.67" effort="100" velocity="1.5"/>
  </joint>

  <!-- [HD] hand_palm_link: inertial; collision: bounding box of [HS] hand_v0/palm.stl -->
  <link name="hand_palm_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.15"/>
      <inertia ixx="0.015" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.015"/></inertial>
    <collision><origin xyz="0.0001 0 -0.024"/><geometry><box size="0.0366 0.06 0.0479"/></geometry></collision>
  </link>
  <joint name="hand_palm_joint" type="fixed">
    <origin xyz="0.012 0 0.1405" rpy="0 0 3.14159265359"/>  <!-- [HD] hand_palm_joint (its literal pi) -->
    <parent link="wrist_roll_link"/><child link="hand_palm_link"/>
  </joint>

  <!-- The genrob hand is attached at `hand` by genrob; these frames carry no mass and no geometry. -->
  <link name="hand"/>
  <joint name="hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="hand_palm_link"/><child link="hand"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="hand"/><child link="tcp"/>
  </joint>
</robot>
