# A tiny consumer of the installed package: configured, built and run by CTest
# (tests/package_tests.cmake), so packaging cannot rot silently.
cmake_minimum_required(VERSION 3.16)
project(ccplan_consumer LANGUAGES CXX)
find_package(ccplan CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ccplan::ccplan)
