# A to B (5 m) with an obstacle 45 deg to the right of the front face's direction: a 0.4 m box
# centred on the walker's right side line (y = -b = -0.40 m), 2.5 m from A and yawed 45 deg, so
# that walking straight its corner meets the front-right corner region of the footprint
# obliquely, not the front face square on.
name: ab_45r
start: [0.0, 0.0, 0.0]           # A: x, y, theta [m, m, rad]
goal: [5.0, 0.0]                 # B [m]
obstacles:
  - {type: box, center: [2.5, -0.40], size: [0.4, 0.4], yaw: 0.7853981633974483}
