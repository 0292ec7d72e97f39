# Experiments behind the library's defaults (docs/planning.md, "Choosing the defaults"). The
# tuning tool shares the benchmarks' problem suite (bench/problem_suite.hpp, header-only).
add_executable(tune_irrt tune_irrt.cpp)
target_link_libraries(tune_irrt PRIVATE ccplan CLI11::CLI11 ccplan_warnings)
target_include_directories(tune_irrt PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(tune_irrt PRIVATE CCPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The measurement behind the distance field's build method (docs/sdf.md, "Why exact queries").
# Off by default: it needs two libraries the library itself does not.
if(CCPLAN_BUILD_FIELD_COMPARISON)
  # Debian installs OpenVDB's find module, not a package config, under its library directory.
  find_file(CCPLAN_OPENVDB_FIND_MODULE FindOpenVDB.cmake
            PATH_SUFFIXES lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB lib/cmake/OpenVDB)
  if(NOT CCPLAN_OPENVDB_FIND_MODULE)
    message(FATAL_ERROR "CCPLAN_BUILD_FIELD_COMPARISON: FindOpenVDB.cmake not found (apt-get install libopenvdb-dev)")
  endif()
  get_filename_component(openvdbModuleDir ${CCPLAN_OPENVDB_FIND_MODULE} DIRECTORY)
  list(APPEND CMAKE_MODULE_PATH ${openvdbModuleDir})
  find_package(OpenVDB REQUIRED)
  find_package(dynamicEDT3D REQUIRED)
  add_executable(compare_fields compare_fields.cpp)
  target_link_libraries(compare_fields PRIVATE ccplan CLI11::CLI11 OpenVDB::openvdb ${DYNAMICEDT3D_LIBRARIES})
  target_include_directories(compare_fields PRIVATE ${DYNAMICEDT3D_INCLUDE_DIRS})
  target_compile_definitions(compare_fields PRIVATE CCPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
