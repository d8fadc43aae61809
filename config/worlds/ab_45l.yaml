# The mirror of ab_45r: the obstacle 45 deg to the left, met by the front-left corner region.
name: ab_45l
start: [0.0, 0.0, 0.0]           # A: x, y, theta [m, m, rad]
goal: [5.0, 0.0]                 # B [m]
obstacles:
  - {type: box, center: [2.5, 0.40], size: [0.4, 0.4], yaw: 0.7853981633974483}
