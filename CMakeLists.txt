cmake_minimum_required(VERSION 3.16)
# One version: the C API header's CBMPC_VERSION_* (its MAJOR is the library's SOVERSION, see the
# ABI policy in cbmpc.h); package.xml must say the same.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/iwander_cbmpc/cbmpc.h IWANDER_VERSION_LINES
  REGEX "^#define CBMPC_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*#define CBMPC_VERSION_${part} ([0-9]+).*" "\\1" IWANDER_VERSION_${part}
    "${IWANDER_VERSION_LINES}")
endforeach()
set(IWANDER_VERSION "${IWANDER_VERSION_MAJOR}.${IWANDER_VERSION_MINOR}.${IWANDER_VERSION_PATCH}")
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/package.xml IWANDER_PACKAGE_XML)
if(NOT IWANDER_PACKAGE_XML MATCHES "<version>${IWANDER_VERSION}</version>")
  message(FATAL_ERROR "package.xml's <version> differs from cbmpc.h's CBMPC_VERSION ${IWANDER_VERSION}")
endif()
project(iwander_cbmpc VERSION ${IWANDER_VERSION} LANGUAGES C CXX)

# Plain CMake on Debian 12's own ROS 1 packages: no catkin. ROS is linked through pkg-config
# only (see shared/ROS-NOTES.md: find_package of ROS configs drags catkin in).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(IWANDER_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI)" OFF)
option(IWANDER_BUILD_TESTS "Build the test suites" ON)

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

function(iwander_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(IWANDER_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# ---- ROS-free core --------------------------------------------------------------------------
add_library(iwander_cbmpc_core
  src/core/settings.cpp
  src/core/settings_fields.cpp
  src/core/kinematics.cpp
  src/core/admittance_reference.cpp
  src/core/footprint_cbf.cpp
  src/core/ocp_model.cpp
  src/core/slsqp_ocp_solver.cpp
  src/core/solver/input_preconditioner.cpp
  src/core/solver/hull_pruning.cpp
  src/core/solver/hildreth_qp.cpp
  src/core/solver/face_cells.cpp
  src/core/ocp_record.cpp
  src/core/braking.cpp
  src/core/cbmpc_controller.cpp
  src/core/variable_admittance.cpp
  src/core/metrics.cpp
  src/core/input_watchdog.cpp
  src/core/safe_envelope.cpp
)
add_library(iwander_cbmpc::core ALIAS iwander_cbmpc_core)
target_include_directories(iwander_cbmpc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(iwander_cbmpc_core PUBLIC Eigen3::Eigen PRIVATE NLopt::nlopt)
set_target_properties(iwander_cbmpc_core PROPERTIES EXPORT_NAME core OUTPUT_NAME iwander_cbmpc_core)
iwander_warnings(iwander_cbmpc_core)

# ---- ROS-free kinematic point world (closed-loop demo and tests) ----------------------------
add_library(iwander_cbmpc_sim src/sim/point_world.cpp src/sim/closed_loop.cpp
  src/sim/simulated_user.cpp)
add_library(iwander_cbmpc::sim ALIAS iwander_cbmpc_sim)
target_link_libraries(iwander_cbmpc_sim PUBLIC iwander_cbmpc_core)
# The obstacle world, simulated LiDARs and base of the simulator. yaml-cpp reads the
# world files and stays private; perception is public for LaserScan and MountPose.
find_package(yaml-cpp REQUIRED)
target_sources(iwander_cbmpc_sim PRIVATE src/sim/walker_simulation.cpp src/sim/world.cpp src/sim/lidar_sim.cpp
  src/sim/occupancy_grid.cpp src/sim/map_file.cpp
  src/sim/omni_base.cpp)
# The paper's experiments as a seeded protocol run on worker threads. The thread
# library goes in as its plain flags (empty with glibc >= 2.34), not as Threads::Threads: the
# exported sim target then needs no find_dependency(Threads) in the package config.
find_package(Threads REQUIRED)
target_sources(iwander_cbmpc_sim PRIVATE src/sim/protocol.cpp src/sim/campaign.cpp
  src/sim/stall_analysis.cpp)
target_link_libraries(iwander_cbmpc_sim PUBLIC ${CMAKE_THREAD_LIBS_INIT})
target_link_libraries(iwander_cbmpc_sim PUBLIC iwander_cbmpc_supervisor PRIVATE yaml-cpp)
set_target_properties(iwander_cbmpc_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME iwander_cbmpc_sim)
iwander_warnings(iwander_cbmpc_sim)

# ---- ROS-free scan fusion (PCL voxel binning stays private to its .cpp) ---------------------
find_package(PCL 1.10 REQUIRED COMPONENTS common filters)
add_library(iwander_cbmpc_perception src/perception/scan_fusion.cpp)
add_library(iwander_cbmpc::perception ALIAS iwander_cbmpc_perception)
target_link_libraries(iwander_cbmpc_perception
  PUBLIC iwander_cbmpc_core
  PRIVATE pcl_common pcl_filters)
set_target_properties(iwander_cbmpc_perception PROPERTIES
  EXPORT_NAME perception OUTPUT_NAME iwander_cbmpc_perception)
iwander_warnings(iwander_cbmpc_perception)

# ---- ROS-free control-period supervisor: the one period the node, the trials and the fuzz
# harness all run (checks, safety action, deadline, backup, command history) ----------------
add_library(iwander_cbmpc_supervisor src/supervisor/control_period_supervisor.cpp
  src/supervisor/obstacle_aware_brake.cpp src/supervisor/solve_latency_injection.cpp
  src/supervisor/status_narrator.cpp src/supervisor/stopping_guard.cpp)
add_library(iwander_cbmpc::supervisor ALIAS iwander_cbmpc_supervisor)
target_link_libraries(iwander_cbmpc_supervisor PUBLIC iwander_cbmpc_core iwander_cbmpc_perception)
set_target_properties(iwander_cbmpc_supervisor PROPERTIES
  EXPORT_NAME supervisor OUTPUT_NAME iwander_cbmpc_supervisor)
iwander_warnings(iwander_cbmpc_supervisor)

# ---- C API ----------------------------------------------------------------------------------
add_library(iwander_cbmpc_capi SHARED src/capi/cbmpc.cpp)
add_library(iwander_cbmpc::cbmpc ALIAS iwander_cbmpc_capi)
target_include_directories(iwander_cbmpc_capi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(iwander_cbmpc_capi PRIVATE iwander_cbmpc_core)
set_target_properties(iwander_cbmpc_capi PROPERTIES
  EXPORT_NAME cbmpc OUTPUT_NAME cbmpc
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(iwander_cbmpc_capi PRIVATE CBMPC_BUILDING_LIBRARY
  CBMPC_VERSION_STRING="${PROJECT_VERSION}")
iwander_warnings(iwander_cbmpc_capi)

# ---- ROS 1 nodes (thin adapters; ROS linked through pkg-config only, see ROS-NOTES.md) -------
option(IWANDER_BUILD_ROS "Build the ROS 1 nodes" ON)
if(IWANDER_BUILD_ROS)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(ROS REQUIRED IMPORTED_TARGET roscpp tf2_ros sensor_msgs geometry_msgs
    nav_msgs visualization_msgs diagnostic_updater std_msgs rosgraph_msgs)
  # roslaunch and rostest find executables under lib/<pkg> of a prefix holding a .catkin file:
  # the build tree is laid out like an install space so the tests run from it.
  set(IWANDER_NODE_DIR ${PROJECT_BINARY_DIR}/lib/iwander_cbmpc)
  add_executable(cbmpc_controller_node
    src/ros/controller_node_main.cpp src/ros/controller_node.cpp src/ros/conversions.cpp
    src/ros/parameter_loader.cpp src/ros/marker_builder.cpp)
  target_link_libraries(cbmpc_controller_node PRIVATE iwander_cbmpc_supervisor PkgConfig::ROS)
  set_target_properties(cbmpc_controller_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IWANDER_NODE_DIR})
  iwander_warnings(cbmpc_controller_node)
  add_executable(cbmpc_simulator_node src/ros/simulator_node.cpp src/ros/world_markers.cpp)
  target_link_libraries(cbmpc_simulator_node PRIVATE iwander_cbmpc_sim PkgConfig::ROS)
  set_target_properties(cbmpc_simulator_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IWANDER_NODE_DIR})
  iwander_warnings(cbmpc_simulator_node)
  # The replay's player and comparison are scripts: copied beside the nodes (a symbolic link
  # there, seen through the catkin test's workspace inside build/, loops for roslaunch's
  # search of the package folder), installed with them.
  foreach(script replay_player.py replay_compare.py)
    configure_file(scripts/${script} ${IWANDER_NODE_DIR}/${script} COPYONLY)
    install(PROGRAMS scripts/${script} DESTINATION lib/iwander_cbmpc)
  endforeach()
  file(WRITE ${PROJECT_BINARY_DIR}/.catkin "")
  # The package itself, for rospack, roslaunch and rosrun working from the build tree (what a
  # catkin devel space holds): share/<pkg> with the manifest and links to the launch, config and
  # rviz folders. ROS_PACKAGE_PATH points here (scripts/ros_env.sh), not at the source tree:
  # rosrun skips every executable below <package folder>/build/, where the nodes are built.
  set(IWANDER_SHARE_DIR ${PROJECT_BINARY_DIR}/share/iwander_cbmpc)
  configure_file(package.xml ${IWANDER_SHARE_DIR}/package.xml COPYONLY)
  foreach(folder launch config rviz)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${IWANDER_SHARE_DIR}/${folder} SYMBOLIC)
  endforeach()
  install(TARGETS cbmpc_controller_node cbmpc_simulator_node RUNTIME DESTINATION lib/iwander_cbmpc)
  # An empty .catkin marks the prefix as a space in which roslaunch looks for lib/<pkg>.
  install(FILES ${PROJECT_BINARY_DIR}/.catkin DESTINATION .)
  install(DIRECTORY launch config rviz DESTINATION ${CMAKE_INSTALL_DATADIR}/iwander_cbmpc
    PATTERN "README.md" EXCLUDE)
endif()

# ---- tools and benchmarks -------------------------------------------------------------------
add_executable(cbmpc_solve_instances tools/cbmpc_solve_instances.cpp)
target_link_libraries(cbmpc_solve_instances PRIVATE iwander_cbmpc_capi nlohmann_json::nlohmann_json)
iwander_warnings(cbmpc_solve_instances)

add_executable(cbmpc_demo_closed_loop tools/cbmpc_demo_closed_loop.cpp)
target_link_libraries(cbmpc_demo_closed_loop PRIVATE iwander_cbmpc_sim)
iwander_warnings(cbmpc_demo_closed_loop)

add_executable(cbmpc_sim_trial tools/cbmpc_sim_trial.cpp)
target_link_libraries(cbmpc_sim_trial PRIVATE iwander_cbmpc_sim)
target_compile_definitions(cbmpc_sim_trial PRIVATE
  IWANDER_WORLDS_DIR="${PROJECT_SOURCE_DIR}/config/worlds")
iwander_warnings(cbmpc_sim_trial)

add_executable(cbmpc_protocol tools/cbmpc_protocol.cpp)
target_link_libraries(cbmpc_protocol PRIVATE iwander_cbmpc_sim)
target_compile_definitions(cbmpc_protocol PRIVATE
  IWANDER_WORLDS_DIR="${PROJECT_SOURCE_DIR}/config/worlds")
iwander_warnings(cbmpc_protocol)

add_executable(cbmpc_replay_ocp tools/cbmpc_replay_ocp.cpp)
target_link_libraries(cbmpc_replay_ocp PRIVATE iwander_cbmpc_core)
iwander_warnings(cbmpc_replay_ocp)

add_executable(cbmpc_settings_table tools/cbmpc_settings_table.cpp)
target_link_libraries(cbmpc_settings_table PRIVATE iwander_cbmpc_supervisor)
iwander_warnings(cbmpc_settings_table)

add_executable(cbmpc_campaign tools/cbmpc_campaign.cpp)
target_link_libraries(cbmpc_campaign PRIVATE iwander_cbmpc_sim)
iwander_warnings(cbmpc_campaign)

add_executable(cbmpc_bench_scaling bench/bench_scaling.cpp)
target_link_libraries(cbmpc_bench_scaling PRIVATE iwander_cbmpc_sim)
iwander_warnings(cbmpc_bench_scaling)

add_executable(cbmpc_bench_closed_loop bench/bench_closed_loop.cpp)
target_link_libraries(cbmpc_bench_closed_loop PRIVATE iwander_cbmpc_sim)
target_compile_definitions(cbmpc_bench_closed_loop PRIVATE
  IWANDER_WORLDS_DIR="${PROJECT_SOURCE_DIR}/config/worlds")
iwander_warnings(cbmpc_bench_closed_loop)

add_executable(cbmpc_bench_transparency bench/bench_transparency.cpp)
target_link_libraries(cbmpc_bench_transparency PRIVATE iwander_cbmpc_sim)
iwander_warnings(cbmpc_bench_transparency)

add_executable(cbmpc_bench_contact bench/bench_contact.cpp)
target_link_libraries(cbmpc_bench_contact PRIVATE iwander_cbmpc_sim)
iwander_warnings(cbmpc_bench_contact)

add_executable(cbmpc_bench_scan_fusion bench/bench_scan_fusion.cpp)
target_link_libraries(cbmpc_bench_scan_fusion PRIVATE iwander_cbmpc_perception iwander_cbmpc_supervisor)
iwander_warnings(cbmpc_bench_scan_fusion)

# ---- fuzzing: libFuzzer harnesses, clang only (scripts/run_fuzz.sh) ----------------
option(IWANDER_BUILD_FUZZERS
  "Build the libFuzzer harnesses (clang); sanitizes the core, perception and C API libraries" OFF)
if(IWANDER_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- install and export ---------------------------------------------------------------------
install(TARGETS iwander_cbmpc_core iwander_cbmpc_sim iwander_cbmpc_perception
  iwander_cbmpc_supervisor iwander_cbmpc_capi
  EXPORT iwander_cbmpcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/iwander_cbmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cbmpc_solve_instances cbmpc_demo_closed_loop cbmpc_sim_trial cbmpc_protocol cbmpc_campaign
  cbmpc_replay_ocp cbmpc_settings_table
  cbmpc_bench_closed_loop cbmpc_bench_contact cbmpc_bench_scaling
  cbmpc_bench_scan_fusion cbmpc_bench_transparency
  RUNTIME DESTINATION lib/iwander_cbmpc)  # ROS layout: lib/<pkg>, never multiarch
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/iwander_cbmpc)
# The simulator's world files; with ROS on they come with the whole config folder above.
if(NOT IWANDER_BUILD_ROS)
  install(DIRECTORY config/worlds DESTINATION ${CMAKE_INSTALL_DATADIR}/iwander_cbmpc/config)
endif()
install(EXPORT iwander_cbmpcTargets NAMESPACE iwander_cbmpc::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/iwander_cbmpc)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/iwander_cbmpcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/iwander_cbmpcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/iwander_cbmpc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/iwander_cbmpcConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/iwander_cbmpcConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/iwander_cbmpcConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/iwander_cbmpc)

# ---- tests ----------------------------------------------------------------------------------
if(IWANDER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
