# The controller's settings that differ in the built-in simulator, loaded over
# cbmpc_controller.yaml by sim.launch and replay.launch (a recorded simulator run).

fusion:
  # The simulated user's legs stand inside the frame near its rear: they move with the walker
  # and are self hits, not obstacles (the box must lie inside the footprint) [m]:
  # [x_min, y_min, x_max, y_max] in the base frame.
  self_hit_box: [-0.41, -0.23, -0.25, 0.23]

watchdog:
  # The simulator publishes each 40 Hz tick's scans and then its /clock; on a loaded machine the
  # controller's timer can run before the last four ticks' scans are delivered, which reads as a
  # scan exactly one period (0.100 s) old, at the robot's 0.1 s limit. A fifth tick (0.125 s)
  # absorbs that; a LiDAR that misses two controller ticks is still stale [s].
  scan_timeout_s: 0.125
