<?xml version="1.0"?>
<!--
  genrob aliengo_z1: a Unitree Z1 arm on the trunk of a Unitree Aliengo, carrying the genrob hand.
  Written for genrob (compact: kinematics, limits, primitive collision shapes only).

  Sources of the numbers:
  * Z1 arm: Unitree's z1 description (as shipped in example-robot-data's z1.urdf, which the tests compare this
    chain against): joint origins are pure translations:
    joint1 (0, 0, 0.0585) about z, +-2.618;  joint2 (0, 0, 0.045) about y, [0, 2.967];
    joint3 (-0.35, 0, 0) about y, [-2.880, 0];  joint4 (0.218, 0, 0.057) about y, +-1.518;
    joint5 (0.07, 0, 0) about z, +-1.344;  joint6 (0.0492, 0, 0) about x, +-2.793; velocity 3.1415 rad/s.
    Z1's own gripper stator sits 0.051 m along link06's x; genrob's hand base is placed there instead.
  * Aliengo trunk: 0.647 x 0.15 x 0.112 m box (Unitree's aliengo_description); standing trunk height 0.38 m is
    an estimate. The legs are ignored and the base is genrob's virtual x, y, yaw (base="xy_yaw"), as in the
    paper (following Habitat).
  * Choices with no public figure (documented in docs/robots.md): the Z1 base (link00) sits on the trunk's top
    face, 0.10 m ahead of the trunk centre on its centre line; the hand's z axis (approach) is link06's x axis
    and its y axis (fingers) link06's y axis.
  * Collision shapes: our own coarse primitives for drawing in videos.
  Root link frame: on the floor under the trunk centre, z up, x forward.
-->
<robot name="aliengo_z1">
  <link name="base_footprint"/>
  <link name="trunk">
    <collision><origin xyz="0 0 0"/><geometry><box size="0.647 0.15 0.112"/></geometry></collision>
    <collision><origin xyz="0.22 0.12 -0.19"/><geometry><cylinder radius="0.025" length="0.38"/></geometry></collision>
    <collision><origin xyz="0.22 -0.12 -0.19"/><geometry><cylinder radius="0.025" length="0.38"/></geometry></collision>
    <collision><origin xyz="-0.22 0.12 -0.19"/><geometry><cylinder radius="0.025" length="0.38"/></geometry></collision>
    <collision><origin xyz="-0.22 -0.12 -0.19"/><geometry><cylinder radius="0.025" length="0.38"/></geometry></collision>
  </link>
  <joint name="trunk_joint" type="fixed">
    <origin xyz="0 0 0.38" rpy="0 0 0"/>
    <parent link="base_footprint"/><child link="trunk"/>
  </joint>

  <link name="link00">
    <collision><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.045" length="0.06"/></geometry></collision>
  </link>
  <joint name="z1_mount_joint" type="fixed">
    <origin xyz="0.10 0 0.056" rpy="0 0 0"/>
    <parent link="trunk"/><child link="link00"/>
  </joint>

  <link name="link01">
    <collision><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.04" length="0.05"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0.0585" rpy="0 0 0"/>
    <parent link="link00"/><child link="link01"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="3.1415" effort="30"/>
  </joint>

  <link name="link02">
    <collision><origin xyz="-0.175 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.35"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <parent link="link01"/><child link="link02"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.9670597283903604" velocity="3.1415" effort="60"/>
  </joint>

  <link name="link03">
    <collision><origin xyz="0.11 0 0.045" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.22"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <origin xyz="-0.35 0 0" rpy="0 0 0"/>
    <parent link="link02"/><child link="link03"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8797932657906435" upper="0" velocity="3.1415" effort="30"/>
  </joint>

  <link name="link04">
    <collision><origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.07"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <origin xyz="0.218 0 0.057" rpy="0 0 0"/>
    <parent link="link03"/><child link="link04"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5184364492350666" upper="1.5184364492350666" velocity="3.1415" effort="30"/>
  </joint>

  <link name="link05">
    <collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.05"/></geometry></collision>
  </link>
  <joint name="joint5" type="revolute">
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <parent link="link04"/><child link="link05"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3439035240356338" upper="1.3439035240356338" velocity="3.1415" effort="30"/>
  </joint>

  <link name="link06">
    <collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.05"/></geometry></collision>
  </link>
  <joint name="joint6" type="revolute">
    <origin xyz="0.0492 0 0" rpy="0 0 0"/>
    <parent link="link05"/><child link="link06"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="3.1415" effort="30"/>
  </joint>

  <!-- The genrob hand is drawn by the hand env itself; these frames only locate it. -->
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
