# A to B (5 m straight ahead) with nothing in the way: the reference run.
name: ab_none
start: [0.0, 0.0, 0.0]           # A: x, y, theta [m, m, rad]
goal: [5.0, 0.0]                 # B [m]
obstacles: []
