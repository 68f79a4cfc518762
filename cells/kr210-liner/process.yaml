# Default process configuration of the kr210-liner cell.
# NOTE: sections are defined by the stage issues; keys may change.

path:                      # fp-path: the plies to lay, in order
  plies:
    - {name: helix_+45, pattern: helix, angle_deg: 45}    # geodesic-like helix over cylinder and domes
    - {name: helix_-45, pattern: helix, angle_deg: -45}
    - {name: hoop, pattern: hoop, angle_deg: 90}          # cylindrical section only
  point_spacing_mm: 10     # task points along a course

graph:                     # fp-graph: positioner sampling
  positioner:
    - {axis: axis_1, step_deg: 2}                         # endless: full turn
