<?xml version="1.0"?>
<!-- 1-axis turntable (generic): endless vertical axis, faceplate at 0.75 m. Velocity = cell.yaml assumption; effort unused (0). -->
<robot name="turntable_1axis">
  <!-- turntable column on the floor -->
  <link name="base">
    <collision name="column"><origin xyz="0 0 0.35"/><geometry><cylinder radius="0.2" length="0.7"/></geometry></collision>
    <visual name="column"><origin xyz="0 0 0.35"/><geometry><cylinder radius="0.2" length="0.7"/></geometry></visual>
  </link>
  <!-- endless rotation about +Z -->
  <joint name="axis_1" type="continuous">
    <parent link="base"/>
    <child link="flange"/>
    <origin xyz="0 0 0.75" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="1.0471975511965976" effort="0"/>
  </joint>
  <!-- faceplate at z = 0.75 m, z up -->
  <link name="flange">
    <collision name="faceplate"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.25" length="0.05"/></geometry></collision>
    <visual name="faceplate"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.25" length="0.05"/></geometry></visual>
  </link>
</robot>
