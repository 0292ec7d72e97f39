# One GoogleTest executable per tests/test_*.cpp; every TEST becomes a CTest case.
file(GLOB CCPLAN_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(src ${CCPLAN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # fcl: support/exhaustive_oracle.hpp queries FCL directly.
  target_link_libraries(${name} PRIVATE ccplan GTest::gtest GTest::gtest_main ccplan_warnings
                                        nlohmann_json::nlohmann_json fcl)
  target_compile_definitions(${name} PRIVATE
    CCPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CCPLAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(name STREQUAL "test_sdf")
    # Its tests share one grid cache in the build tree (built by the first, loaded by the rest:
    # each test is its own process); the fixture empties it first, so no run reads an old grid.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cpp FIXTURES_REQUIRED sdf_shared_cache)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cpp)
  endif()
endforeach()
add_test(NAME sdf_shared_cache.clear
         COMMAND ${CMAKE_COMMAND} -E rm -rf "${CMAKE_CURRENT_BINARY_DIR}/sdf_shared_cache")
set_tests_properties(sdf_shared_cache.clear PROPERTIES FIXTURES_SETUP sdf_shared_cache)

include("${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake")
include("${CMAKE_CURRENT_SOURCE_DIR}/package_tests.cmake")
# test_stream also runs the ccplan and ccplan_emulator programs.
if(TARGET test_stream AND TARGET ccplan_cli)
  add_dependencies(test_stream ccplan_cli ccplan_emulator)
endif()
