# Private parameters of cbmpc_controller_node.
#
# The defaults live once, in the core's settings structs (paper Table II where the paper gives a
# value; include/iwander_cbmpc/core/settings.h). Every key below is optional; the commented
# lines show the default and its unit. Uncomment a line to change a value. A key of the wrong
# type, an unknown key (a typo) or a violated bound leaves the node unarmed: it publishes zero
# velocity and says why in the log and on /diagnostics. Units are SI.

controller: cbmpc            # cbmpc (CB-MPC, default) | admittance (variable-admittance baseline)
# rate_hz: 10.0              # control loop [Hz]; default 1 / ocp/step_s
base_frame: base_link        # centre of the footprint
odom_frame: odom
lidar_front_right_frame: lidar_front_right
lidar_rear_left_frame: lidar_rear_left

# admittance:
#   mass: [20.0, 20.0, 20.0]      # M_adm [kg, kg, kg m^2] (Table II)
#   damping: [20.0, 20.0, 20.0]   # D_adm [N s/m, N s/m, N m s/rad] (Table II)
# footprint:
#   half_length: 0.45             # a = L/2 [m]
#   half_width: 0.40              # b = W/2 [m]
# ocp:
#   horizon_steps: 20             # N (Table II), 2 .. 200
#   step_s: 0.1                   # T [s] (Table II)
#   weight_tracking: [15.0, 15.0, 45.0]  # Q (Table II)
#   weight_effort: [25.0, 25.0, 50.0]    # R (Table II)
#   weight_jerk: [0.1, 0.1, 0.3]         # K (Table II)
#   cbf_rate: 1.0                 # gamma [1/s] (Table II, typical 0.2 .. 1.5)
#   input_limit: [1.0, 1.0, 1.5]  # drive limits [m/s, m/s, rad/s]
#   slack_weight_linear: 10000.0  # rho_1 (write 1.0e+4, not 1.0e4: YAML 1.1 reads that as text)
#   slack_weight_quadratic: 10000.0  # rho_2
#   max_obstacles: 20             # N_obs points handed to the OCP, 0 .. 1000
#   safety_margin: 0.01           # distance kept from every point [m] (not in the paper)
#   row_face: largest_row         # face a row imposes beyond a corner; largest_value: the paper's
#   corner_face_margin: 0.02      # the smaller face needs floor + this [m] (not in the paper)
#   near_end_beam_angle: 0.2618   # a too-close near end beside a corner on a beam this far [rad]
#                                 # from both faces' lines may take either face (not in the paper)
#   effort_term: reference_deviation  # R on u - u_ref (the walker is its admittance model); absolute: on u (Eq. 3 literally)
#   jerk_term: reference_deviation    # K on d2(u - u_ref)/dt2 (no lag behind the model); absolute: on d2u/dt2
#   yaw_band: 0.0002              # yaw rate between 0 and the reference's, +- this [rad/s]; negative: free (the paper)
# solver:
#   max_solve_time_s: 0.05        # budget per step [s]; the last feasible plan or braking beyond
#   feasibility_tolerance: 1.0e-6 # exact re-check of every CBF row [m/s]
#   max_outer_iterations: 16      # working-set updates per step
# braking:
#   deceleration: [1.0, 1.0, 2.0] # fallback limits [m/s^2, m/s^2, rad/s^2]
#   jerk: [4.0, 4.0, 8.0]         # [m/s^3, m/s^3, rad/s^3]
# baseline:                       # the AC (paper Sec. III-E, Table II)
#   max_extra_damping: 400.0      # D_max [N s/m]
#   activation_distance: 0.8      # d_0 [m]
#   saturation_distance: 0.1      # d_min [m]
#   obstacle_cluster_gap: 0.2     # points closer than this are one obstacle, one dD term [m]
# fusion:
#   voxel_size: 0.10              # kept points at least this far apart [m]
#   max_range: 5.0                # [m]
#   points_per_side: 4            # slots reserved for the nearest points facing each side
#   max_beams: 4096               # a scan with more beams is rejected (the LiDARs have 1081)
# watchdog:
#   scan_timeout_s: 0.1           # a scan older than this is stale (4 periods at 40 Hz) [s]
#   wrench_timeout_s: 0.2         # [s]
#   future_tolerance_s: 0.05      # [s]
#   min_valid_beam_fraction: 0.5  # a scan with fewer valid beams is blind [-]
#   max_plausible_force: 200.0    # a larger planar force brakes (a fall, a fault) [N]
#   max_plausible_torque: 40.0    # [N m]
# supervisor:
#   deadline_s: 0.08              # the period's command is due this long after it starts [s]
#   max_shifted_plan_periods: 3   # missed deadlines in a row on the last plan's tail, then brake
# test_hooks:                     # never on a walker with a person in it
#   solve_latency: {probability: 0.0, scale_s: 0.02, shape: 1.2, max_delay_s: 5.0, seed: 1}
