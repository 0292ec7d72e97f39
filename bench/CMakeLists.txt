# One Google Benchmark executable per bench/bench_*.cpp.
file(GLOB CCPLAN_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(src ${CCPLAN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ccplan benchmark::benchmark ccplan_warnings)
  target_compile_definitions(${name} PRIVATE CCPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
