<?xml version="1.0"?>
<!--
  genrob a2single: a mobile base with a lifting body and one Franka Panda arm, carrying the genrob hand.
  Written for genrob (compact: kinematics, limits, primitive collision shapes only).

  Sources of the numbers:
  * Panda arm: Franka Emika's published modified-DH table (T = RotX(alpha) TransX(a) RotZ(q) TransZ(d)),
    a = 0, 0, 0, 0.0825, -0.0825, 0, 0.088; d = 0.333, 0, 0.316, 0, 0.384, 0, 0;
    alpha = 0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2; flange d = 0.107; hand rotated -pi/4 about z;
    TCP 0.1034 m along the hand's z. Joint position limits and velocity limits (2.175 rad/s for joints 1-4,
    2.61 rad/s for 5-7) as in Franka's datasheet and example-robot-data's panda.urdf, which the tests compare
    this chain against.
  * Base and body: ManiSkill's mobile_panda_single_arm ("A2Single" in the paper): body link 0.1315 m above the
    lift frame; the Panda base (panda_link0) at (0.08083, -0.3012, 0.2885), rpy (pi/2, 0, 0) from the body.
    The base x, y, lift (0 .. 1.6 m) and yaw are genrob's virtual base joints (base="xyz_yaw"), not joints of
    this file; see genrob.robots.registry.
  * Collision shapes: our own coarse primitives (a box body, cylinders around the Panda links); they are for
    drawing the robot in videos, no public figure was used.
  Root link frame: on the floor under the body's yaw axis, z up, after the lift.
-->
<robot name="a2single">
  <link name="base_link">
    <collision><origin xyz="0 0 0.06"/><geometry><box size="0.60 0.50 0.12"/></geometry></collision>
  </link>
  <link name="body_link">
    <collision><origin xyz="0 0 0.35"/><geometry><box size="0.30 0.40 0.70"/></geometry></collision>
  </link>
  <joint name="body_joint" type="fixed">
    <origin xyz="0 0 0.1315" rpy="0 0 0"/>
    <parent link="base_link"/><child link="body_link"/>
  </joint>

  <link name="panda_link0">
    <collision><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.07" length="0.14"/></geometry></collision>
  </link>
  <joint name="panda_mount_joint" type="fixed">
    <origin xyz="0.08083 -0.3012 0.2885" rpy="1.5707963267948966 0 0"/>
    <parent link="body_link"/><child link="panda_link0"/>
  </joint>

  <link name="panda_link1">
    <collision><origin xyz="0 0 -0.10"/><geometry><cylinder radius="0.065" length="0.20"/></geometry></collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/><child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>

  <link name="panda_link2">
    <collision><origin xyz="0 -0.10 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.065" length="0.20"/></geometry></collision>
  </link>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link1"/><child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>

  <link name="panda_link3">
    <collision><origin xyz="0.04 0 -0.05"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
  </link>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link2"/><child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>

  <link name="panda_link4">
    <collision><origin xyz="-0.04 0.19 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.30"/></geometry></collision>
  </link>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link3"/><child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>

  <link name="panda_link5">
    <collision><origin xyz="0 0.04 -0.12"/><geometry><cylinder radius="0.055" length="0.20"/></geometry></collision>
  </link>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link4"/><child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>

  <link name="panda_link6">
    <collision><origin xyz="0.04 0 0"/><geometry><cylinder radius="0.05" length="0.10"/></geometry></collision>
  </link>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link5"/><child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>

  <link name="panda_link7">
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.045" length="0.10"/></geometry></collision>
  </link>
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link6"/><child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>

  <link name="panda_link8"/>
  <joint name="panda_flange_joint" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
    <parent link="panda_link7"/><child link="panda_link8"/>
  </joint>

  <!-- The genrob hand (Panda hand geometry) is drawn by the hand env itself; these frames only locate it. -->
  <link name="hand"/>
  <joint name="hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
    <parent link="panda_link8"/><child link="hand"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="hand"/><child link="tcp"/>
  </joint>
</robot>
