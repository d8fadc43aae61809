# The paper's U-shaped corridor: two legs 1.30 m wide and 4.7 m long, joined by a U turn at
# the far end, about 12 m along the centre line (4.7 + 0.7 + 1.4 + 0.7 + 4.7 = 12.2 m). The
# legs are separated by a divider 0.10 m thick (a real wall: seen edge-on, a wall of zero
# thickness would have no end face for the LiDARs to see); the outer walls are ideal lines
# (thickness 0), seen face-on. The walker starts 1.2 m outside the open end of the lower leg,
# facing into it; B is 1.2 m outside the open end of the upper leg: a trial walks all of the
# corridor and out of it, and the user's slowing down for B happens in the open.
name: u_corridor
start: [-1.2, 0.0, 0.0]          # x, y, theta [m, m, rad]
goal: [-1.2, 1.4]                # [m]
# The sighted user walks the centre line: down the lower leg, across the U turn through the
# middle of its 1.3 m x 2.7 m end (where the walker can turn: its corners sweep a 0.60 m
# radius), back up the upper leg.
route: [[5.35, 0.0], [5.35, 0.7], [5.35, 1.4], [-1.2, 1.4]]
obstacles:
  - {type: wall, from: [0.0, -0.65], to: [6.0, -0.65]}    # outer wall, lower leg and turn
  - {type: wall, from: [6.0, -0.65], to: [6.0, 2.05]}     # end wall of the U turn
  - {type: wall, from: [6.0, 2.05], to: [0.0, 2.05]}      # outer wall, upper leg and turn
  - {type: wall, from: [0.0, 0.70], to: [4.7, 0.70], thickness: 0.10}  # divider, y 0.65..0.75
