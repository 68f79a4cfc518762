# Default process configuration of the planar-2r cell (seed paper benchmark size).
# NOTE: sections are defined by the stage issues; keys may change.

path:                      # fp-path: one closed contour course around the side wall, at mid-height
  point_spacing_mm: 15.9   # 100 task points on the 1.587 m ellipse (the seed's benchmark size)
  chord_tolerance_mm: 1.0  # the benchmark wants exactly 100 points (chord error ~0.25 mm)
  course_width_mm: 25.4    # = tool.lay_down_width_m
  region: {normal: [0.0, 0.0, 1.0], min_angle_deg: 80.0, max_angle_deg: 100.0}   # the side wall
  plies:                   # a horizontal section plane: normal x reference = z
    - {name: contour, method: plane, angle_deg: 0, offsets_m: [0.0], rosette: {normal: [1, 0, 0], reference: [0, 1, 0]}}

graph:                     # fp-graph: positioner sampling
  positioner:
    - {axis: axis_1, step_deg: 1}                         # endless: full turn
