<?xml version="1.0"?>
<!-- KUKA KR 210 R2700-2, primitive collision geometry. Joint origins: kinematics.md sec. 4g KUKA template (a1 0.33, c1 0.645, c2 1.15, -a2 0.115, c3 1.22, c4 0.215); limits and velocities (rad, rad/s): sec. 4a; efforts (Nm): sec. 4a. Collision shapes are approximate envelopes. -->
<robot name="kuka_kr210_r2700_2">
  <!-- fixed base on the floor (z = 0 = mounting surface); 0.9 m footprint -->
  <link name="base_link">
    <collision name="base"><origin xyz="0 0 0.1"/><geometry><box size="0.9 0.9 0.2"/></geometry></collision>
    <visual name="base"><origin xyz="0 0 0.1"/><geometry><box size="0.9 0.9 0.2"/></geometry></visual>
  </link>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.645" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" velocity="2.0383700334041777" effort="7290"/>
  </joint>
  <!-- rotating column (frame at the height of axis 2, on axis 1; its top 0.245 m below axis 2, clear of the
       upper arm at A2 = -5 deg) and shoulder around axis 2 -->
  <link name="link_1">
    <collision name="column"><origin xyz="0 0 -0.345"/><geometry><cylinder radius="0.4" length="0.2"/></geometry></collision>
    <collision name="shoulder"><origin xyz="0.15 0 0"/><geometry><box size="0.7 0.6 0.5"/></geometry></collision>
    <visual name="column"><origin xyz="0 0 -0.345"/><geometry><cylinder radius="0.4" length="0.2"/></geometry></visual>
    <visual name="shoulder"><origin xyz="0.15 0 0"/><geometry><box size="0.7 0.6 0.5"/></geometry></visual>
  </link>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.33 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.443460952792061" upper="-0.08726646259971647" velocity="1.9451694513476803" effort="8910"/>
  </joint>
  <!-- upper arm, axis 2 to axis 3 along x (1.15 m), beside the forearm plane (y < 0) so that the forearm
       folds past it (A3 up to +168 deg) -->
  <link name="link_2">
    <collision name="upper_arm"><origin xyz="0.625 -0.4 0"/><geometry><box size="1.25 0.35 0.35"/></geometry></collision>
    <visual name="upper_arm"><origin xyz="0.625 -0.4 0"/><geometry><box size="1.25 0.35 0.35"/></geometry></visual>
  </link>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="1.15 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.9321531433504737" velocity="1.9547687622336491" effort="6988.8"/>
  </joint>
  <!-- elbow housing around axis 3 with the wrist motors behind it -->
  <link name="link_3">
    <collision name="elbow"><origin xyz="-0.1 0 0.05"/><geometry><box size="0.7 0.46 0.5"/></geometry></collision>
    <visual name="elbow"><origin xyz="-0.1 0 0.05"/><geometry><box size="0.7 0.46 0.5"/></geometry></visual>
  </link>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.115" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" velocity="3.12413936106985" effort="2274.3"/>
  </joint>
  <!-- forearm tube along axis 4, from 0.42 m past the elbow to 0.25 m before the wrist centre (clear of the
       flange at A5 = 125 deg) -->
  <link name="link_4">
    <collision name="forearm"><origin xyz="0.695 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.14" length="0.55"/></geometry></collision>
    <visual name="forearm"><origin xyz="0.695 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.14" length="0.55"/></geometry></visual>
  </link>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="1.22 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.181661564992912" upper="2.181661564992912" velocity="3.001966313430247" effort="1398.3"/>
  </joint>
  <!-- wrist body around axis 5 (wrist centre) -->
  <link name="link_5">
    <collision name="wrist"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.12" length="0.3"/></geometry></collision>
    <visual name="wrist"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.12" length="0.3"/></geometry></visual>
  </link>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" velocity="3.839724354387525" effort="781.6"/>
  </joint>
  <!-- axis-6 flange disc, 0.13 ... 0.215 m from the wrist centre -->
  <link name="link_6">
    <collision name="flange_disc"><origin xyz="0.1725 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.1" length="0.085"/></geometry></collision>
    <visual name="flange_disc"><origin xyz="0.1725 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.1" length="0.085"/></geometry></visual>
  </link>
  <joint name="joint_a6-flange" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0.215 0 0" rpy="0 0 0"/>
  </joint>
  <!-- REP-103 flange frame: x out of the flange -->
  <link name="flange"/>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <!-- tool0: z out of the flange (= OPW end frame, KUKA $NULLFRAME) -->
  <link name="tool0"/>
</robot>
