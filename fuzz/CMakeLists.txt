# libFuzzer harnesses, built with IWANDER_BUILD_FUZZERS=ON and clang; run them with
# scripts/run_fuzz.sh. The libraries under test (core, perception, C API) are instrumented for
# coverage (fuzzer-no-link) and sanitized; the harnesses link libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IWANDER_BUILD_FUZZERS needs clang with libFuzzer: configure with "
    "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (scripts/run_fuzz.sh does)")
endif()

set(IWANDER_FUZZ_SANITIZE "-fsanitize=address,undefined" "-fno-sanitize-recover=undefined"
  "-fno-omit-frame-pointer")
foreach(lib iwander_cbmpc_core iwander_cbmpc_perception iwander_cbmpc_supervisor iwander_cbmpc_capi)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${IWANDER_FUZZ_SANITIZE})
  # Whatever links a sanitized library links the sanitizer runtimes too (the tools and tests of
  # this build tree as well, if someone builds them here).
  target_link_options(${lib} PUBLIC -fsanitize=address,undefined)
endforeach()

# libFuzzer's comparison tracing (part of fuzzer-no-link) took 40 % of the run time in the
# numerical kernels, on Eigen's loop bounds and the SLSQP callbacks, and guides no mutation
# there (their operands are computed doubles, not input bytes): coverage only in these files.
set_source_files_properties(
  ${PROJECT_SOURCE_DIR}/src/core/slsqp_ocp_solver.cpp ${PROJECT_SOURCE_DIR}/src/core/ocp_model.cpp
  ${PROJECT_SOURCE_DIR}/src/core/footprint_cbf.cpp ${PROJECT_SOURCE_DIR}/src/core/kinematics.cpp
  DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)

find_package(PkgConfig REQUIRED)
pkg_check_modules(IWANDER_FUZZ_ROS REQUIRED IMPORTED_TARGET roscpp_serialization sensor_msgs
  geometry_msgs)

function(iwander_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${IWANDER_FUZZ_SANITIZE})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  iwander_warnings(${name})
endfunction()

# ROS 1 messages -> the controller node's pipeline: its message conversions (roscpp-free, so
# linked here) and defaults, and the supervisor with both controllers. No roscpp library.
iwander_fuzzer(fuzz_ros_inputs)
target_sources(fuzz_ros_inputs PRIVATE ${PROJECT_SOURCE_DIR}/src/ros/conversions.cpp)
target_include_directories(fuzz_ros_inputs PRIVATE ${PROJECT_SOURCE_DIR}/src/ros)
target_link_libraries(fuzz_ros_inputs PRIVATE iwander_cbmpc_supervisor
  PkgConfig::IWANDER_FUZZ_ROS)

# The C API with random settings and inputs.
iwander_fuzzer(fuzz_capi)
target_link_libraries(fuzz_capi PRIVATE iwander_cbmpc_capi)
