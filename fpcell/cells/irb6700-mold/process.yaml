# Default process configuration of the irb6700-mold cell.
# NOTE: sections are defined by the stage issues; keys may change.

path:                      # fp-path: the plies to lay, in order (docs/path.md)
  point_spacing_mm: 10.0   # task points along a course
  course_width_mm: 50.8    # 8 tows × 6.35 mm (= tool.lay_down_width_m)
  region: {normal: [0.0, 0.0, 1.0], max_angle_deg: 60.0}   # the saddle on top of the mold block
  plies:                   # angles from the part X axis about part Z
    - {name: ply_0, method: plane, angle_deg: 0}
    - {name: ply_45, method: plane, angle_deg: 45}
    - {name: ply_90, method: offset, angle_deg: 90}      # geodesically parallel courses

graph:                     # fp-graph: positioner sampling
  positioner:
    - {axis: axis_1, step_deg: 5, range_deg: [-60, 60]}   # tilt (bounded; mechanical range ±90°)
    - {axis: axis_2, step_deg: 5}                         # turn, endless: full turn

transit:                   # fp-plan: programs start at HOME, go to the first course and come back after the last
  home: [0, 0, 0, 0, 30, 0, 0, 0]   # controller values, deg: rax_1…rax_6, eax_a, eax_b

post:                      # fp-post: the head's digital outputs on this cell's IRC5 (KRL $OUT numbers if posted to KUKA)
  signals:
    feed: {rapid: doAfpFeed, krl: 1}
    cut: {rapid: doAfpCut, krl: 2}
    clamp: {rapid: doAfpClamp, krl: 3}
    heater: {rapid: doAfpHeater, krl: 4}
    compaction: {rapid: doAfpCompact, krl: 5}
  rapid:
    zone: z5
