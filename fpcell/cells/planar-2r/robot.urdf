<?xml version="1.0"?>
<!-- Planar 2R benchmark arm (l1 0.8 m, l2 0.6 m), joints about +Z, arm plane = base XY plane. Not a real product: limits and speeds are assumptions (see cell.yaml). Efforts unused (0). -->
<robot name="planar_2r">
  <!-- pedestal from the floor (z = -0.825) to 45 mm below the arm plane (z = 0) -->
  <link name="base_link">
    <collision name="pedestal"><origin xyz="0 0 -0.435"/><geometry><cylinder radius="0.12" length="0.78"/></geometry></collision>
    <visual name="pedestal"><origin xyz="0 0 -0.435"/><geometry><cylinder radius="0.12" length="0.78"/></geometry></visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.5707963267948966" effort="0"/>
  </joint>
  <!-- link 1: l1 = 0.8 m along x -->
  <link name="link_1">
    <collision name="link_1"><origin xyz="0.4 0 0"/><geometry><box size="0.96 0.08 0.04"/></geometry></collision>
    <visual name="link_1"><origin xyz="0.4 0 0"/><geometry><box size="0.96 0.08 0.04"/></geometry></visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="2.0943951023931953" effort="0"/>
  </joint>
  <!-- link 2: l2 = 0.6 m along x; the box ends 0.1 m before the tip to leave room for the tool -->
  <link name="link_2">
    <collision name="link_2"><origin xyz="0.225 0 0"/><geometry><box size="0.55 0.05 0.03"/></geometry></collision>
    <visual name="link_2"><origin xyz="0.225 0 0"/><geometry><box size="0.55 0.05 0.03"/></geometry></visual>
  </link>
  <joint name="joint_2-flange" type="fixed">
    <parent link="link_2"/>
    <child link="flange"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>
  <!-- tip of link 2: x along link 2, z = +Z -->
  <link name="flange"/>
</robot>
