# Reference cell: planar 2R arm + 1-axis turntable following a closed elliptic contour, sized like
# the seed paper's benchmark (two-axis robot, one-axis positioner, 100 task points, 1° step).
# Schema: docs/cell-format.md. Not a real product: every figure here is an assumption.
# World: floor at z = 0; the arm plane is z = 0.825 m (robot base frame), the turntable axis is
# 1.0 m in front of the robot; the plate's side wall spans z = 0.80 … 0.85 m.
# The task is position only: a 2R arm cannot also orient its tip, so the TCP orientation is free.
schema: fpcell.cell/1
name: planar-2r
description: planar 2R arm following the side wall of a 0.6 × 0.4 m elliptic plate on an endless turntable (seed benchmark)

robot:
  model: planar 2R benchmark arm (l1 0.8 m, l2 0.6 m)
  urdf: robot.urdf
  base_link: base_link
  flange_link: flange                # tip of link 2, x along link 2
  kinematics: {type: planar2r, l1_m: 0.8, l2_m: 0.6}
  joints:
    - {joint: joint_1, lower_deg: -170, upper_deg: 170, velocity_deg_s: 90, acceleration_deg_s2: 300,
       jerk_deg_s3: 3000, assumption: "benchmark arm: 1.57 rad/s, 5.2 rad/s², jerk 10 × acceleration per s"}
    - {joint: joint_2, lower_deg: -150, upper_deg: 150, velocity_deg_s: 120, acceleration_deg_s2: 360,
       jerk_deg_s3: 3600, assumption: "benchmark arm: 2.09 rad/s, 6.3 rad/s², jerk 10 × acceleration per s"}

positioner:
  model: 1-axis turntable
  urdf: positioner.urdf
  base_link: base
  flange_link: flange                # faceplate at z = 0.75 m, z up
  axes:
    - {joint: axis_1, endless: true, velocity_deg_s: 60, acceleration_deg_s2: 120, jerk_deg_s3: 1200,
       assumption: "benchmark turntable: slower than the arm, jerk 10 × acceleration per s"}

placements:
  T_world_robot: {xyz_m: [0, 0, 0.825]}      # arm plane at the middle of the plate's side wall
  T_world_positioner: {xyz_m: [1.0, 0, 0]}

tool:                                # small roller at the arm tip, in the flange frame
  T_flange_tcp: {xyz_m: [0, 0, 0]}   # TCP = tip of link 2
  body:                              # roller holder behind the roller, must stay clear of the part
    - {name: holder, box: {size_m: [0.085, 0.03, 0.03]}, pose: {xyz_m: [-0.0775, 0, 0]}}
  roller:                            # vertical axis, its front (+x) at the TCP
    - {name: roller, cylinder: {radius_m: 0.015, length_m: 0.04}, pose: {xyz_m: [-0.015, 0, 0]}}
  lay_down_width_m: 0.0254

part:                                # closed solid: ellipse semi-axes 0.3 (x) and 0.2 (y) m, z 0 … 0.05 m
  mesh: contour_plate.stl            # made by scripts/make_parts.py
  units: m
  T_pflange_part: {xyz_m: [0, 0, 0.05]}    # on the riser, 1 mm clear

fixtures:                            # riser inside the contour (r 0.15 < 0.2 m)
  - {name: riser, cylinder: {radius_m: 0.15, length_m: 0.049}, pose: {xyz_m: [0, 0, 0.0245]}}

environment:                         # world frame
  - {name: floor, box: {size_m: [6, 6, 0.02]}, pose: {xyz_m: [0, 0, -0.011]}}     # top 1 mm below z = 0
  # Fence 2 m around the robot (reach 1.4 m), 1.2 m beyond the turntable.
  - {name: fence_back, box: {size_m: [0.05, 4.1, 1.5]}, pose: {xyz_m: [-2.025, 0, 0.75]}}
  - {name: fence_front, box: {size_m: [0.05, 4.1, 1.5]}, pose: {xyz_m: [2.525, 0, 0.75]}}
  - {name: fence_left, box: {size_m: [4.6, 0.05, 1.5]}, pose: {xyz_m: [0.25, 2.025, 0.75]}}
  - {name: fence_right, box: {size_m: [4.6, 0.05, 1.5]}, pose: {xyz_m: [0.25, -2.025, 0.75]}}

controller:                          # no real controller; KUKA naming so programs can still be written
  brand: kuka
  robot_joints:
    sign: [1, 1]
    offset_deg: [0, 0]
  j23_coupled: false
  external_axes: [E1]
