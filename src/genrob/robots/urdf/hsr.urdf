<?xml version="1.0"?>
<!--
  genrob hsr: Toyota HSR-B's 5-DoF arm on its omnidirectional base, carrying the genrob hand.
  Written for genrob (compact: kinematics, limits, primitive collision shapes only).

  Sources of the numbers (Toyota's hsrb_description, hsrb4s model, as summarised in genrob's DESIGN notes §4):
  * arm_lift_joint: prismatic +z at (0, 0, 0.340) from the base footprint, 0 .. 0.69 m.
  * arm_flex_joint: revolute about -y at (0.141, 0.078, 0) from the lift link, [-2.62, 0].
  * arm_roll_joint: revolute about +z at (0.005, 0, 0.345) from the flex link, [-2.09, 3.84].
  * wrist_flex_joint: revolute about -y, [-1.92, 1.22]; wrist_roll_joint: revolute about +z, [-1.92, 3.67].
    No offset between arm_roll, wrist_flex and wrist_roll is given in our source, so the three axes meet at one
    point here (genrob's choice, documented in docs/robots.md).
  * hand_palm_link at (0.012, 0, 0.1405) from the wrist roll link, rotated pi about z.
  * The arm points straight up at q = 0.
  * Velocity limits: genrob's estimates (no figure in our sources): lift 0.15 m/s, arm joints 1.0-1.5 rad/s.
  * genrob mounts its hand's base frame on hand_palm_link (its z along the palm's z); TCP 0.1034 m further on.
  * The base x, y and yaw are genrob's virtual base joints (base="xy_yaw"), not joints of this file.
  * Collision shapes: our own coarse primitives for drawing in videos.
  Root link frame: on the floor under the base centre, z up.
-->
<robot name="hsr">
  <link name="base_footprint">
    <collision><origin xyz="0 0 0.12"/><geometry><cylinder radius="0.22" length="0.24"/></geometry></collision>
  </link>
  <link name="torso_link">
    <collision><origin xyz="0 0 0.50"/><geometry><box size="0.16 0.16 0.50"/></geometry></collision>
  </link>
  <joint name="torso_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_footprint"/><child link="torso_link"/>
  </joint>

  <link name="arm_lift_link">
    <collision><origin xyz="0.07 0.04 0.0"/><geometry><box size="0.16 0.14 0.12"/></geometry></collision>
  </link>
  <joint name="arm_lift_joint" type="prismatic">
    <origin xyz="0 0 0.340" rpy="0 0 0"/>
    <parent link="base_footprint"/><child link="arm_lift_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.69" velocity="0.15" effort="100"/>
  </joint>

  <link name="arm_flex_link">
    <collision><origin xyz="0 0 0.17"/><geometry><cylinder radius="0.05" length="0.34"/></geometry></collision>
  </link>
  <joint name="arm_flex_joint" type="revolute">
    <origin xyz="0.141 0.078 0" rpy="0 0 0"/>
    <parent link="arm_lift_link"/><child link="arm_flex_link"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.62" upper="0" velocity="1.0" effort="100"/>
  </joint>

  <link name="arm_roll_link">
    <collision><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.045" length="0.06"/></geometry></collision>
  </link>
  <joint name="arm_roll_joint" type="revolute">
    <origin xyz="0.005 0 0.345" rpy="0 0 0"/>
    <parent link="arm_flex_link"/><child link="arm_roll_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="3.84" velocity="1.5" effort="100"/>
  </joint>

  <link name="wrist_flex_link">
    <collision><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.04" length="0.06"/></geometry></collision>
  </link>
  <joint name="wrist_flex_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="arm_roll_link"/><child link="wrist_flex_link"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.92" upper="1.22" velocity="1.5" effort="100"/>
  </joint>

  <link name="wrist_roll_link">
    <collision><origin xyz="0 0 0.09"/><geometry><cylinder radius="0.04" length="0.10"/></geometry></collision>
  </link>
  <joint name="wrist_roll_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="wrist_flex_link"/><child link="wrist_roll_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.92" upper="3.67" velocity="1.5" effort="100"/>
  </joint>

  <link name="hand_palm_link"/>
  <joint name="hand_palm_joint" type="fixed">
    <origin xyz="0.012 0 0.1405" rpy="0 0 3.141592653589793"/>
    <parent link="wrist_roll_link"/><child link="hand_palm_link"/>
  </joint>

  <!-- The genrob hand is drawn by the hand env itself; these frames only locate it. -->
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
