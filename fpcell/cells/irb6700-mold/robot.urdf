<?xml version="1.0"?>
<!-- ABB IRB 6700-200/2.60, primitive collision geometry. Joint origins: kinematics.md sec. 4g ABB template with the xacro numbers; limits and velocities (rad, rad/s): sec. 4d. Efforts are not published (0 = unused). The passive balancing-cylinder joints are left out. Collision shapes are approximate envelopes. -->
<robot name="abb_irb6700_200_260">
  <!-- fixed base on the floor (z = 0 = mounting surface) -->
  <link name="base_link">
    <collision name="base"><origin xyz="0 0 0.125"/><geometry><box size="0.9 0.8 0.25"/></geometry></collision>
    <visual name="base"><origin xyz="0 0 0.125"/><geometry><box size="0.9 0.8 0.25"/></geometry></visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.78" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.9198621771937625" effort="0"/>
  </joint>
  <!-- rotating column (frame at the height of axis 2, on axis 1) and shoulder around axis 2 -->
  <link name="link_1">
    <collision name="column"><origin xyz="0 0 -0.39"/><geometry><cylinder radius="0.42" length="0.28"/></geometry></collision>
    <collision name="shoulder"><origin xyz="0.225 0 -0.015"/><geometry><box size="0.65 0.64 0.53"/></geometry></collision>
    <visual name="column"><origin xyz="0 0 -0.39"/><geometry><cylinder radius="0.42" length="0.28"/></geometry></visual>
    <visual name="shoulder"><origin xyz="0.225 0 -0.015"/><geometry><box size="0.65 0.64 0.53"/></geometry></visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.32 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.1344640137963142" upper="1.4835298641951802" velocity="1.9198621771937625" effort="0"/>
  </joint>
  <!-- upper arm, axis 2 to axis 3 along z (1.125 m) -->
  <link name="link_2">
    <collision name="upper_arm"><origin xyz="0 0 0.5625"/><geometry><box size="0.36 0.36 1.325"/></geometry></collision>
    <visual name="upper_arm"><origin xyz="0 0 0.5625"/><geometry><box size="0.36 0.36 1.325"/></geometry></visual>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 1.125" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="1.2217304763960306" velocity="1.9198621771937625" effort="0"/>
  </joint>
  <!-- elbow housing around axis 3 with the wrist motors behind it -->
  <link name="link_3">
    <collision name="elbow"><origin xyz="-0.1 0 0.1"/><geometry><box size="0.7 0.42 0.6"/></geometry></collision>
    <visual name="elbow"><origin xyz="-0.1 0 0.1"/><geometry><box size="0.7 0.42 0.6"/></geometry></visual>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5.235987755982989" upper="5.235987755982989" velocity="3.3161255787892263" effort="0"/>
  </joint>
  <!-- forearm tube along axis 4, from 0.42 m past the elbow to 0.25 m before the wrist centre (clear of the
       upper arm at axis 3 = 70 deg and of the flange at axis 5 = 130 deg) -->
  <link name="link_4">
    <collision name="forearm"><origin xyz="0.65625 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.14" length="0.4725"/></geometry></collision>
    <visual name="forearm"><origin xyz="0.65625 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.14" length="0.4725"/></geometry></visual>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="1.1425 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2689280275926285" upper="2.2689280275926285" velocity="2.6179938779914944" effort="0"/>
  </joint>
  <!-- wrist body around axis 5 (wrist centre) -->
  <link name="link_5">
    <collision name="wrist"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.12" length="0.3"/></geometry></collision>
    <visual name="wrist"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.12" length="0.3"/></geometry></visual>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.6651914291880923" effort="0"/>
  </joint>
  <!-- axis-6 flange disc; the frame is on the flange face, x out of the flange -->
  <link name="link_6">
    <collision name="flange_disc"><origin xyz="-0.035 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.1" length="0.07"/></geometry></collision>
    <visual name="flange_disc"><origin xyz="-0.035 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.1" length="0.07"/></geometry></visual>
  </link>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <!-- tool0: z out of the flange (= OPW end frame) -->
  <link name="tool0"/>
</robot>
