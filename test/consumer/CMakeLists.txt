# A downstream project: finds the installed package and links the C API and the core.
cmake_minimum_required(VERSION 3.16)
project(iwander_cbmpc_consumer LANGUAGES C CXX)
# SameMajorVersion: the C API's ABI is that of its major version (cbmpc.h).
find_package(iwander_cbmpc 1.0 REQUIRED)
add_executable(consumer_c main.c)
target_link_libraries(consumer_c PRIVATE iwander_cbmpc::cbmpc)
add_executable(consumer_cpp main.cpp)
target_compile_features(consumer_cpp PRIVATE cxx_std_17)
target_link_libraries(consumer_cpp PRIVATE iwander_cbmpc::core)
