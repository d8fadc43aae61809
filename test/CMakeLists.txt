# Unit suites per module (linking only the core), the C API suites, and the source-tree lints.
find_package(GTest REQUIRED)
find_package(Python3 COMPONENTS Interpreter)

# One GoogleTest suite: test/<area>/<name>.cpp linked against <library> only, labelled
# "unit;<area>". The sim suites also get the folder of the shipped world files.
function(iwander_gtest area name library)
  add_executable(${name} ${area}/${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    IWANDER_WORLDS_DIR="${PROJECT_SOURCE_DIR}/config/worlds"
    IWANDER_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  iwander_warnings(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  set_tests_properties(${name} PROPERTIES LABELS "unit;${area}")
endfunction()

foreach(suite test_kinematics test_footprint_cbf test_admittance_reference test_ocp_model
        test_settings test_braking test_cbmpc_controller test_variable_admittance test_metrics
        test_input_watchdog test_safe_envelope test_effort_term test_ocp_record
        test_solver_contact test_percentile test_input_preconditioner test_hull_pruning
        test_hildreth_qp test_face_cells)
  iwander_gtest(core ${suite} iwander_cbmpc_core)
endforeach()
# The closed-loop suite runs the core in the point world of the sim library.
iwander_gtest(core test_closed_loop iwander_cbmpc_sim)

foreach(suite test_simulated_user test_world test_occupancy_grid test_lidar_sim test_omni_base
        test_walker_simulation test_office_world
        test_fault_closed_loop)
  iwander_gtest(sim ${suite} iwander_cbmpc_sim)
endforeach()
# The control-period supervisor: its brake and latency hook alone, and in the closed loop at a
# wall with every fault class (the simulator's base, LiDARs and wall).
iwander_gtest(supervisor test_obstacle_aware_brake iwander_cbmpc_supervisor)
iwander_gtest(supervisor test_stopping_guard iwander_cbmpc_supervisor)
iwander_gtest(supervisor test_status_narrator iwander_cbmpc_supervisor)
iwander_gtest(supervisor test_control_period_supervisor iwander_cbmpc_sim)
# The simulated protocol of the paper's experiments.
iwander_gtest(sim test_protocol iwander_cbmpc_sim)
# The randomised safety campaign: its worlds, and a 50-episode run whose exit status says
# whether the CB-MPC collided, penetrated or froze in free space anywhere, with 30 % of its
# solves delayed by the seeded heavy-tailed latency hook (deadline misses as CPU starvation
# makes them, but reproducible); a 2 s solver budget, so that the machine's own load adds none.
iwander_gtest(sim test_campaign iwander_cbmpc_sim)
iwander_gtest(sim test_stall_analysis iwander_cbmpc_sim)
add_test(NAME test_campaign_50
  COMMAND $<TARGET_FILE:cbmpc_campaign> --episodes 50 --jobs 2 --seed 1 --max-solve-time 2
          --inject-latency 0.3 --out ${CMAKE_CURRENT_BINARY_DIR}/campaign_50)
# About 150 s in the plain build on the 2-core AMD EPYC VM (with the stall analysis and the
# path search of unreached episodes), several times that under ASan + UBSan: the timeout
# leaves room for a slower machine.
# Two worker threads: not beside the real-time fault rostests (see test_catkin_workspace).
set_tests_properties(test_campaign_50 PROPERTIES LABELS "integration" TIMEOUT 1800
  RESOURCE_LOCK simulator_stack)

# Scan fusion: links only the perception library (PCL stays behind it).
iwander_gtest(perception test_scan_fusion iwander_cbmpc_perception)

# The C API: a C99 consumer (compiled as C), a C++ contract suite, and a ctypes driver.
add_executable(test_capi_c capi/test_capi_c.c)
target_link_libraries(test_capi_c PRIVATE iwander_cbmpc_capi m)
target_compile_options(test_capi_c PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME test_capi_c COMMAND test_capi_c)
set_tests_properties(test_capi_c PROPERTIES LABELS "unit;capi")

add_executable(test_capi_contract capi/test_capi_contract.cpp)
# The core too: the suite checks the C settings struct against the core's field table.
target_link_libraries(test_capi_contract PRIVATE iwander_cbmpc_capi iwander_cbmpc_core GTest::gtest
  GTest::gtest_main)
iwander_warnings(test_capi_contract)
# The suite replaces the global operator new/delete (malloc/free) to count allocations; GCC 12
# then reports inlined std::allocator pairs as mismatched, which they are not.
target_compile_options(test_capi_contract PRIVATE -Wno-mismatched-new-delete)
add_test(NAME test_capi_contract COMMAND test_capi_contract --gtest_color=no)
set_tests_properties(test_capi_contract PROPERTIES LABELS "unit;capi")

# The ABI policy (cbmpc.h): the SONAME carries CBMPC_VERSION_MAJOR, the project's major version.
# (CMAKE_READELF: the binutils readelf CMake found for the toolchain.)
set(IWANDER_READELF readelf)
if(CMAKE_READELF)
  set(IWANDER_READELF ${CMAKE_READELF})
endif()
add_test(NAME test_capi_soname COMMAND ${IWANDER_READELF} -d $<TARGET_FILE:iwander_cbmpc_capi>)
set_tests_properties(test_capi_soname PROPERTIES LABELS "unit;capi"
  PASS_REGULAR_EXPRESSION "\\(SONAME\\)[^\n]*\\[libcbmpc\\.so\\.${PROJECT_VERSION_MAJOR}\\]")

add_test(NAME test_capi_ctypes
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/capi/test_capi_ctypes.py
          $<TARGET_FILE:iwander_cbmpc_capi>)
set_tests_properties(test_capi_ctypes PROPERTIES LABELS "unit;capi")
# Sanitized builds (scripts/run_sanitized_tests.sh): Debian's unsanitized interpreter must load
# the ASan runtime before the library, so it is preloaded; the interpreter's own allocations at
# exit are not ours, so leak detection is off in this process only (test_capi_c and
# test_capi_contract check the library's leaks).
set(IWANDER_SANITIZER_PRELOAD "" CACHE FILEPATH
  "Sanitizer runtime to preload into the Python interpreter of test_capi_ctypes (sanitized builds)")
if(IWANDER_SANITIZER_PRELOAD)
  set_tests_properties(test_capi_ctypes PROPERTIES ENVIRONMENT_MODIFICATION
    "LD_PRELOAD=set:${IWANDER_SANITIZER_PRELOAD};ASAN_OPTIONS=string_append::detect_leaks=0")
endif()

# The benchmark tool end to end on the first instances of the shared set, scored by score.py.
set(IWANDER_BENCH_DIR "${PROJECT_SOURCE_DIR}/../shared/bench" CACHE PATH
  "Folder of the omni-cbf-mpc solver benchmark (instances/, best_costs.json, score.py)")
add_test(NAME test_solve_instances
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_solve_instances.py
          $<TARGET_FILE:cbmpc_solve_instances> ${IWANDER_BENCH_DIR})
set_tests_properties(test_solve_instances PROPERTIES LABELS "integration")

# The protocol end to end: cbmpc_protocol --quick (2 subjects, obstacle task, run with 2 jobs and
# with 1) into the build tree, then the analysis script and a check of its report; and the
# analysis alone on synthetic degenerate fixtures (n too small, no variance, one controller).
add_test(NAME test_protocol_quick
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_protocol_quick.py
          $<TARGET_FILE:cbmpc_protocol> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/protocol_quick)
set_tests_properties(test_protocol_quick PROPERTIES LABELS "integration" TIMEOUT 120
  RESOURCE_LOCK simulator_stack)
add_test(NAME test_analyze_protocol
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_analyze_protocol.py
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/analyze_protocol_fixtures)
set_tests_properties(test_analyze_protocol PROPERTIES LABELS "unit;tools" TIMEOUT 120)

# The core, perception and simulator trees must stay ROS-free (ROS headers are on the system
# include path, so only a test can hold this line).
add_test(NAME test_core_is_ros_free
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_ros_free.py ${PROJECT_SOURCE_DIR})
set_tests_properties(test_core_is_ros_free PROPERTIES LABELS "lint")

# Every executable answers --help / -h with its usage and rejects an unknown option with exit 2;
# the nodes do so without a master (ROS_MASTER_URI points at a closed port).
set(IWANDER_CLI_EXECUTABLES
  $<TARGET_FILE:cbmpc_campaign> $<TARGET_FILE:cbmpc_demo_closed_loop> $<TARGET_FILE:cbmpc_protocol>
  $<TARGET_FILE:cbmpc_sim_trial> $<TARGET_FILE:cbmpc_solve_instances>
  $<TARGET_FILE:cbmpc_bench_closed_loop> $<TARGET_FILE:cbmpc_bench_scaling>
  $<TARGET_FILE:cbmpc_bench_scan_fusion> $<TARGET_FILE:cbmpc_bench_transparency>
  $<TARGET_FILE:cbmpc_bench_contact> $<TARGET_FILE:cbmpc_replay_ocp>
  $<TARGET_FILE:cbmpc_settings_table>)
if(IWANDER_BUILD_ROS)
  list(APPEND IWANDER_CLI_EXECUTABLES $<TARGET_FILE:cbmpc_controller_node>
       $<TARGET_FILE:cbmpc_simulator_node>)
endif()
# The contact benchmark keeps running: one short run per scene, no collision, and the records of
# the solver's contact tests solve again through cbmpc_replay_ocp.
add_test(NAME test_bench_contact_smoke
  COMMAND $<TARGET_FILE:cbmpc_bench_contact> --seeds 1 --duration 3)
set_tests_properties(test_bench_contact_smoke PROPERTIES LABELS "tools" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "collisions: 0\n" FAIL_REGULAR_EXPRESSION "collisions: [1-9]")
add_test(NAME test_replay_ocp_records
  COMMAND $<TARGET_FILE:cbmpc_replay_ocp>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/ocp_records/gap_between_walls_within_margin.ocp
          ${CMAKE_CURRENT_SOURCE_DIR}/data/ocp_records/clutter_restart_at_rest.ocp
          ${CMAKE_CURRENT_SOURCE_DIR}/data/ocp_records/corner_face_wave.ocp)
set_tests_properties(test_replay_ocp_records PROPERTIES LABELS "tools" TIMEOUT 120
  PASS_REGULAR_EXPRESSION "0 of 3 did not converge")

add_test(NAME test_cli_help
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_cli_help.py ${IWANDER_CLI_EXECUTABLES})
set_tests_properties(test_cli_help PROPERTIES LABELS "lint" TIMEOUT 120)

# Every launch argument a user may set says what it does (roslaunch --ros-args prints it).
add_test(NAME test_launch_docs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_launch_docs.py ${PROJECT_SOURCE_DIR})
set_tests_properties(test_launch_docs PROPERTIES LABELS "lint")

# package.xml declares every dependency the code uses (Python imports, find_package, pkg-config,
# launch-file nodes, commands of the scripts), each resolved to its Debian package on this
# machine; and the check notices when one declaration of each kind is removed.
add_test(NAME test_dependency_closure
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_dependency_closure.py
          ${PROJECT_SOURCE_DIR})
add_test(NAME test_dependency_closure_self_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_dependency_closure.py
          ${PROJECT_SOURCE_DIR} --self-test diagnostic_msgs nav_msgs yaml-cpp roscpp tf2_ros rviz
          python3-scipy rostest clang)
set_tests_properties(test_dependency_closure test_dependency_closure_self_test PROPERTIES
  LABELS "lint" TIMEOUT 120)

# Install, then build and run a downstream project against the installed package.
add_test(NAME test_install_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_install_consumer.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(test_install_consumer PROPERTIES LABELS "integration")

# rostest suites: the controller node against scripted scans, wrench and TF. rostest starts its
# own master on a free port, so they run in parallel; the build tree is a workspace for
# roslaunch (lib/iwander_cbmpc + .catkin), the source tree is the package.
if(IWANDER_BUILD_ROS)
  # The nodes reach each other through localhost (ROS_HOSTNAME), so the tests pass on a machine
  # whose hostname does not resolve; rostest starts its own master on a free port, so a running
  # roscore is left alone. The package is the source tree (the test nodes live in test/ros).
  set(IWANDER_ROSTEST_ENVIRONMENT "CMAKE_PREFIX_PATH=${PROJECT_BINARY_DIR}"
    "ROS_PACKAGE_PATH=${PROJECT_SOURCE_DIR}" "PATH=/usr/bin:$ENV{PATH}"
    "ROS_HOME=${PROJECT_BINARY_DIR}/ros_home" "ROS_HOSTNAME=localhost"
    "IWANDER_ALL_CORE_SETTINGS=${PROJECT_BINARY_DIR}/all_core_settings.yaml")
  # Every core setting at its default, for rostest_every_core_setting.
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/all_core_settings.yaml
    COMMAND cbmpc_settings_table --yaml-uncommented > ${PROJECT_BINARY_DIR}/all_core_settings.yaml
    DEPENDS cbmpc_settings_table VERBATIM)
  add_custom_target(all_core_settings ALL DEPENDS ${PROJECT_BINARY_DIR}/all_core_settings.yaml)
  foreach(suite forward_push wall stale_both stale_front_right stale_rear_left tf_missing
          future_stamp admittance_forward_push tf_lost scan_wrong_frame scan_second_publisher
          mount_moved ft_mount_moved deadline_missed_wall future_odom sim_front_cbmpc
          sim_front_admittance
          sim_corridor_cbmpc sim_corridor_reversed_cbmpc sim_office_cbmpc
          fault_lidar_silent fault_lidars_silent fault_frozen_stamp fault_valid_beams_0
          fault_valid_beams_10 fault_valid_beams_50 fault_valid_beams_zero_both
          fault_valid_beams_beyond_max_front_right fault_ft_silent fault_wrench_spike
          fault_clock_jump
          bad_param_wrong_type bad_param_unknown_key bad_param_bound_violated
          bad_param_row_face bad_param_unsafe_envelope bad_param_unsafe_fusion
          every_core_setting)
    add_test(NAME rostest_${suite}
      COMMAND /usr/bin/rostest --pkgdir=${PROJECT_SOURCE_DIR} --package=iwander_cbmpc
              --results-base-dir ${PROJECT_BINARY_DIR}/test_results
              ${CMAKE_CURRENT_SOURCE_DIR}/ros/${suite}.test)
    set_tests_properties(rostest_${suite} PROPERTIES LABELS "rostest" TIMEOUT 150
      ENVIRONMENT "${IWANDER_ROSTEST_ENVIRONMENT}")
  endforeach()
  # A simulator run recorded into a bag and replayed into the controller: the commands match.
  add_test(NAME test_replay
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_replay.sh ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/replay)
  set_tests_properties(test_replay PROPERTIES LABELS "rostest;simulator_stack" TIMEOUT 400
    ENVIRONMENT "${IWANDER_ROSTEST_ENVIRONMENT}" RESOURCE_LOCK simulator_stack)
  # rosrun and roslaunch from the build tree as scripts/ros_env.sh makes it a workspace.
  add_test(NAME test_rosrun_build_tree
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_rosrun_build_tree.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_rosrun_build_tree PROPERTIES LABELS "integration")
  # The package in a catkin workspace (catkin_make_isolated --install), used from the install
  # space: rospack, rosrun and a whole sim.launch trial. Builds the package once more without
  # tests (about 2 min on 2 cores); not rerun in the sanitized stage (it rebuilds by itself).
  # The workspace is a temporary folder outside the source tree: its src/ links back to the
  # source, and a link loop inside the package folder sends roslaunch's search for a node
  # script (which follows links) into it until the path is too long (test_replay failed so).
  add_test(NAME test_catkin_workspace
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_catkin_workspace.sh ${PROJECT_SOURCE_DIR})
  # Its build takes both cores for two minutes: never beside the real-time fault rostests
  # (a loaded machine delays their scans past the staleness limit they are measured against).
  set_tests_properties(test_catkin_workspace PROPERTIES LABELS "integration;catkin_workspace"
    TIMEOUT 900 RESOURCE_LOCK simulator_stack)
  # Two rostests again with a hostname that does not resolve and a foreign roscore on 11311.
  add_test(NAME test_network_independence
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_network_independence.sh ${PROJECT_BINARY_DIR}
            "^rostest_(forward_push|sim_front_cbmpc)$")
  set_tests_properties(test_network_independence PROPERTIES LABELS "rostest" TIMEOUT 400
    RESOURCE_LOCK simulator_stack)
  # The whole-stack simulator runs are the heaviest: one at a time, so two of them do not
  # share the two cores (lockstep keeps them correct under load, but slower).
  set_tests_properties(rostest_sim_front_cbmpc rostest_sim_front_admittance
    rostest_sim_corridor_cbmpc rostest_sim_corridor_reversed_cbmpc rostest_sim_office_cbmpc PROPERTIES
    RESOURCE_LOCK simulator_stack TIMEOUT 180)
  # Fault injection through the whole stack: at real time (1x), one at a time with the
  # other whole-stack runs, so that a loaded machine cannot delay the scans past the 0.1 s
  # staleness limit the faults are measured against.
  set_tests_properties(rostest_fault_lidar_silent rostest_fault_lidars_silent
    rostest_fault_frozen_stamp rostest_fault_valid_beams_0 rostest_fault_valid_beams_10
    rostest_fault_valid_beams_50 rostest_fault_valid_beams_zero_both
    rostest_fault_valid_beams_beyond_max_front_right rostest_fault_ft_silent
    rostest_fault_wrench_spike rostest_fault_clock_jump PROPERTIES RESOURCE_LOCK simulator_stack)
  # Label of the whole-stack runs in the simulator's lockstep, for scripts/run_sanitized_tests.sh
  # (under ASan a run can stall in the lockstep; see there).
  set_property(TEST rostest_sim_front_cbmpc rostest_sim_front_admittance rostest_sim_corridor_cbmpc
    rostest_sim_corridor_reversed_cbmpc rostest_sim_office_cbmpc rostest_fault_lidar_silent
    rostest_fault_lidars_silent
    rostest_fault_frozen_stamp rostest_fault_valid_beams_0 rostest_fault_valid_beams_10
    rostest_fault_valid_beams_50 rostest_fault_valid_beams_zero_both
    rostest_fault_valid_beams_beyond_max_front_right rostest_fault_ft_silent
    rostest_fault_wrench_spike rostest_fault_clock_jump test_network_independence
    APPEND PROPERTY LABELS simulator_stack)
endif()

if(IWANDER_BUILD_ROS)
  # Marker lint: needs the message headers, not a master.
  add_executable(test_marker_builder ros/test_marker_builder.cpp
    ${PROJECT_SOURCE_DIR}/src/ros/marker_builder.cpp ${PROJECT_SOURCE_DIR}/src/ros/world_markers.cpp)
  target_include_directories(test_marker_builder PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
  target_link_libraries(test_marker_builder PRIVATE iwander_cbmpc_sim PkgConfig::ROS GTest::gtest
    GTest::gtest_main)
  iwander_warnings(test_marker_builder)
  add_test(NAME test_marker_builder COMMAND test_marker_builder --gtest_color=no)
  set_tests_properties(test_marker_builder PROPERTIES LABELS "unit;ros")
  # The node's message conversions (message headers only, no master).
  add_executable(test_conversions ros/test_conversions.cpp ${PROJECT_SOURCE_DIR}/src/ros/conversions.cpp)
  target_include_directories(test_conversions PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
  target_link_libraries(test_conversions PRIVATE iwander_cbmpc_core iwander_cbmpc_perception
    PkgConfig::ROS GTest::gtest GTest::gtest_main)
  iwander_warnings(test_conversions)
  add_test(NAME test_conversions COMMAND test_conversions --gtest_color=no)
  set_tests_properties(test_conversions PROPERTIES LABELS "unit;ros")
endif()

# The commented YAML and the README's settings table are the field table's output.
add_test(NAME test_settings_docs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_settings_docs.py
          ${PROJECT_SOURCE_DIR} $<TARGET_FILE:cbmpc_settings_table>)
set_tests_properties(test_settings_docs PROPERTIES LABELS "lint")
# The committed office map is its generator's output.
add_test(NAME test_office_map
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_office_map.py
          ${PROJECT_SOURCE_DIR})
set_tests_properties(test_office_map PROPERTIES LABELS "lint")
