<?xml version="1.0"?>
<!-- 1-axis horizontal headstock (generic; no datasheet, kinematics.md sec. 5): endless axis along +X at 1.1 m. The tailstock is part of the cell environment. Velocity = cell.yaml assumption; effort unused (0). -->
<robot name="headstock_1axis">
  <!-- headstock housing on the floor; the rotation axis is +X at z = 1.1 m -->
  <link name="base">
    <collision name="headstock"><origin xyz="-0.05 0 0.675"/><geometry><box size="0.6 0.7 1.35"/></geometry></collision>
    <visual name="headstock"><origin xyz="-0.05 0 0.675"/><geometry><box size="0.6 0.7 1.35"/></geometry></visual>
  </link>
  <!-- E1: endless rotation about +X -->
  <joint name="axis_1" type="continuous">
    <parent link="base"/>
    <child link="flange"/>
    <origin xyz="0.3 0 1.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit velocity="1.5707963267948966" effort="0"/>
  </joint>
  <!-- faceplate: frame on its face, x along the rotation axis towards the part -->
  <link name="flange">
    <collision name="faceplate"><origin xyz="-0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.25" length="0.05"/></geometry></collision>
    <visual name="faceplate"><origin xyz="-0.025 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.25" length="0.05"/></geometry></visual>
  </link>
</robot>
