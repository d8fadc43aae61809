# A to B (5 m) with a box across the A->B line, its near face parallel to the walker's front
# face, 2.5 m from A: wider (1.0 m) than the footprint (0.8 m), so walking straight meets it
# with the whole front face.
name: ab_front
start: [0.0, 0.0, 0.0]           # A: x, y, theta [m, m, rad]
goal: [5.0, 0.0]                 # B [m]
obstacles:
  - {type: box, center: [2.6, 0.0], size: [0.2, 1.0], yaw: 0.0}   # near face at x = 2.5 m
