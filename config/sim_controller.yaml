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
  # The same order makes a scan stamped with its tick arrive before the clock reaches the tick:
  # it reads as up to one tick (25 ms) in the future on an idle machine, and on a loaded one,
  # with the clock's messages queued behind the scans, three ticks (0.075 s, a fault test that
  # expects no reaction braked on it under ctest -j2). Four ticks; a clock that jumps (the
  # clock_jump fault, 2 s) or a sensor 1 s ahead is still caught [s].
  future_tolerance_s: 0.1
