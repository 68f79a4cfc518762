<?xml version="1.0"?>
<!-- 2-axis tilt-and-turn positioner (generic tilt-then-rotate model, kinematics.md sec. 5): tilt about +X at 0.9 m, turntable axis perpendicular (vertical at tilt 0). Velocities = cell.yaml assumptions; efforts unused (0). -->
<robot name="tilt_turn_2axis">
  <!-- two pedestals carrying the tilt axis (+X at z = 0.9 m) -->
  <link name="base">
    <collision name="drive_pedestal"><origin xyz="-0.95 0 0.525"/><geometry><box size="0.3 0.6 1.05"/></geometry></collision>
    <collision name="idler_pedestal"><origin xyz="0.95 0 0.525"/><geometry><box size="0.3 0.6 1.05"/></geometry></collision>
    <visual name="drive_pedestal"><origin xyz="-0.95 0 0.525"/><geometry><box size="0.3 0.6 1.05"/></geometry></visual>
    <visual name="idler_pedestal"><origin xyz="0.95 0 0.525"/><geometry><box size="0.3 0.6 1.05"/></geometry></visual>
  </link>
  <!-- tilt: horizontal axis +X, range +-90 deg -->
  <joint name="axis_1" type="revolute">
    <parent link="base"/>
    <child link="tilt"/>
    <origin xyz="0 0 0.9" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <!-- tilting cradle between the pedestals, with the turntable drive -->
  <link name="tilt">
    <collision name="cradle_beam"><origin xyz="0 0 -0.25"/><geometry><box size="1.6 0.6 0.2"/></geometry></collision>
    <collision name="cradle_end_drive"><origin xyz="-0.775 0 -0.15"/><geometry><box size="0.05 0.3 0.4"/></geometry></collision>
    <collision name="cradle_end_idler"><origin xyz="0.775 0 -0.15"/><geometry><box size="0.05 0.3 0.4"/></geometry></collision>
    <collision name="turn_drive"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.3" length="0.25"/></geometry></collision>
    <visual name="cradle_beam"><origin xyz="0 0 -0.25"/><geometry><box size="1.6 0.6 0.2"/></geometry></visual>
    <visual name="cradle_end_drive"><origin xyz="-0.775 0 -0.15"/><geometry><box size="0.05 0.3 0.4"/></geometry></visual>
    <visual name="cradle_end_idler"><origin xyz="0.775 0 -0.15"/><geometry><box size="0.05 0.3 0.4"/></geometry></visual>
    <visual name="turn_drive"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.3" length="0.25"/></geometry></visual>
  </link>
  <!-- turn: endless, axis vertical at tilt 0, faceplate 0.15 m above the tilt axis -->
  <joint name="axis_2" type="continuous">
    <parent link="tilt"/>
    <child link="flange"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="1.5707963267948966" effort="0"/>
  </joint>
  <!-- turntable faceplate: frame on its face, z up at tilt 0 -->
  <link name="flange">
    <collision name="faceplate"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.45" length="0.05"/></geometry></collision>
    <visual name="faceplate"><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.45" length="0.05"/></geometry></visual>
  </link>
</robot>
