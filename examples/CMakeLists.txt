# The numbered C++ examples (examples/NN_name.cpp -> executable example_NN_name). When the tests
# are on, each also runs as a CTest case, so they cannot rot. The Python examples
# (examples/NN_name.py) run in tests/python/test_examples.py.
file(GLOB CCPLAN_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*.cpp")
foreach(src ${CCPLAN_EXAMPLE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE ccplan::ccplan ccplan_warnings)
  if(CCPLAN_BUILD_TESTS)
    add_test(NAME example.${name} COMMAND example_${name})
    set_tests_properties(example.${name} PROPERTIES LABELS example TIMEOUT 120)
  endif()
endforeach()
