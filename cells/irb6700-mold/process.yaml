# Default process configuration of the irb6700-mold cell.
# NOTE: sections are defined by the stage issues; keys may change.

path:                      # fp-path: the plies to lay, in order (angles from the part X axis)
  plies:
    - {name: ply_0, pattern: plane, angle_deg: 0}         # courses = sections of the top surface by parallel planes
    - {name: ply_45, pattern: plane, angle_deg: 45}
    - {name: ply_90, pattern: plane, angle_deg: 90}
  point_spacing_mm: 10     # task points along a course

graph:                     # fp-graph: positioner sampling
  positioner:
    - {axis: axis_1, step_deg: 5, range_deg: [-60, 60]}   # tilt (bounded; mechanical range ±90°)
    - {axis: axis_2, step_deg: 5}                         # turn, endless: full turn
