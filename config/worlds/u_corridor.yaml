# The paper's U-shaped corridor: 1.30 m wide, about 12 m along its centre line (two 4.7 m legs
# joined by a 1.3 m x 2.6 m U turn: 4.7 + 0.65 + 1.3 + 0.65 + 4.7 = 12.0 m). Walls are ideal
# lines (thickness 0); the divider between the legs is one wall seen from both sides. The walker
# starts 0.6 m outside the open end of the lower leg, facing into it; B is 0.6 m outside the
# open end of the upper leg: a trial walks all of the corridor and out of it.
name: u_corridor
start: [-0.6, 0.0, 0.0]          # x, y, theta [m, m, rad]
goal: [-0.6, 1.3]                # [m]
# The sighted user walks the centre line: down the lower leg, across the U turn through the
# middle of its 1.3 m x 2.6 m end (where the walker can turn: its corners sweep a 0.60 m
# radius), back up the upper leg.
route: [[5.35, 0.0], [5.35, 0.65], [5.35, 1.3], [-0.6, 1.3]]
obstacles:
  - {type: wall, from: [0.0, -0.65], to: [6.0, -0.65]}   # outer wall, lower leg and turn
  - {type: wall, from: [6.0, -0.65], to: [6.0, 1.95]}    # end wall of the U turn
  - {type: wall, from: [6.0, 1.95], to: [0.0, 1.95]}     # outer wall, upper leg and turn
  - {type: wall, from: [0.0, 0.65], to: [4.7, 0.65]}     # divider between the legs
