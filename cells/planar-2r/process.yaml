# Default process configuration of the planar-2r cell (seed paper benchmark size).
# NOTE: sections are defined by the stage issues; keys may change.

path:                      # fp-path: one closed contour course on the side wall, at mid-height
  plies:
    - {name: contour, pattern: contour, height_m: 0.025, points: 100}

graph:                     # fp-graph: positioner sampling
  positioner:
    - {axis: axis_1, step_deg: 1}                         # endless: full turn
