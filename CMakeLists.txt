cmake_minimum_required(VERSION 3.16)
# The one source of the version: passed to the code and the Python module as CCPLAN_VERSION.
project(ccplan VERSION 0.1.0 DESCRIPTION "C-space planning for cable-driven continuum manipulators"
        LANGUAGES CXX)

set(CCPLAN_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(CCPLAN_TOP_LEVEL ON)
endif()

option(CCPLAN_BUILD_TESTS "Build the GoogleTest suite" ${CCPLAN_TOP_LEVEL})
option(CCPLAN_BUILD_BENCHMARKS "Build the Google Benchmark executables" ${CCPLAN_TOP_LEVEL})
option(CCPLAN_BUILD_CLI "Build the ccplan command-line tool" ${CCPLAN_TOP_LEVEL})
option(CCPLAN_BUILD_EXAMPLES "Build the numbered C++ examples" ${CCPLAN_TOP_LEVEL})
option(CCPLAN_BUILD_PYTHON "Build the pybind11 module" OFF)
option(CCPLAN_BUILD_FUZZERS "Build the libFuzzer scene-parser target (needs clang)" OFF)
option(CCPLAN_BUILD_FIELD_COMPARISON
       "Build tools/compare_fields (the sdf field against OpenVDB and DynamicEDT3D; needs libopenvdb-dev, libdynamicedt3d-dev)" OFF)
option(CCPLAN_INSTALL "Generate the install target" ${CCPLAN_TOP_LEVEL})

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(CompilerSettings)
include(Dependencies)

file(GLOB_RECURSE CCPLAN_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.cpp")
add_library(ccplan ${CCPLAN_SOURCES})
add_library(ccplan::ccplan ALIAS ccplan)
# The sampler's draws must round as OMPL's sampler's (a multiply and an add, never fused).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties("${PROJECT_SOURCE_DIR}/src/planning/ompl/counting_sampler.cpp"
                              PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()
set_target_properties(ccplan PROPERTIES POSITION_INDEPENDENT_CODE ON
                                        VERSION ${PROJECT_VERSION} EXPORT_NAME ccplan)
target_compile_features(ccplan PUBLIC cxx_std_17)
target_include_directories(ccplan PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The library's internal headers (src/io/...), never installed.
target_include_directories(ccplan PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_definitions(ccplan PUBLIC CCPLAN_VERSION="${PROJECT_VERSION}" ${CCPLAN_EIGEN_ABI_DEFINITION})
target_link_libraries(ccplan
  PUBLIC Eigen3::Eigen ompl::ompl fcl assimp::assimp
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:ccplan_warnings>)

if(CCPLAN_BUILD_CLI)
  file(GLOB CCPLAN_CLI_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/apps/cli/*.cpp")
  add_executable(ccplan_cli ${CCPLAN_CLI_SOURCES})
  set_target_properties(ccplan_cli PROPERTIES OUTPUT_NAME ccplan)
  target_link_libraries(ccplan_cli PRIVATE ccplan CLI11::CLI11 nlohmann_json::nlohmann_json ccplan_warnings)
  # The command line is an in-tree program: it writes numbers with the library's internal
  # formatter (src/io/format.hpp), so its messages match the library's.
  target_include_directories(ccplan_cli PRIVATE "${PROJECT_SOURCE_DIR}/src")
  add_executable(ccplan_emulator apps/emulator/ccplan_emulator.cpp)  # the controller emulator of docs/streaming.md
  target_link_libraries(ccplan_emulator PRIVATE ccplan CLI11::CLI11 ccplan_warnings)
  include(ccplanPlotlyJs)
endif()

if(CCPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CCPLAN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
  add_subdirectory(tools)
endif()
if(CCPLAN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(CCPLAN_BUILD_PYTHON)
  add_subdirectory(bindings/python)
endif()
if(CCPLAN_BUILD_FUZZERS)
  enable_testing()  # here too: ctest -L fuzz in a build with CCPLAN_BUILD_TESTS=OFF
  add_subdirectory(tests/fuzz)
endif()
if(CCPLAN_INSTALL)
  include(Install)
endif()

include(Summary)
