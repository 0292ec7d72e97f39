# One executable per bench/bench_*.cpp, linked to ccplan and Google Benchmark. Sources with
# BENCHMARK_MAIN() get Google Benchmark's main from that macro; the others (bench_table2)
# have their own main(), so nothing here links benchmark_main. CLI11 and nlohmann_json are
# header-only and offered to every benchmark.
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

file(GLOB CCPLAN_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
set(CCPLAN_BENCH_TARGETS "")
foreach(src ${CCPLAN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ccplan benchmark::benchmark CLI11::CLI11 nlohmann_json::nlohmann_json
                                        ccplan_warnings)
  target_compile_definitions(${name} PRIVATE CCPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  list(APPEND CCPLAN_BENCH_TARGETS ${name})
endforeach()
add_custom_target(ccplan_benchmarks DEPENDS ${CCPLAN_BENCH_TARGETS})

# Smoke runs in CTest (label "bench"), so no benchmark can rot: every bench_*.cpp found
# above, whoever wrote it, runs briefly. What "briefly" means, per source:
#   - a line "// smoke-args: ARGS" runs it with ARGS (one test per such line);
#   - otherwise a Google Benchmark binary (BENCHMARK_MAIN or benchmark::Initialize) runs
#     every benchmark with --benchmark_min_time=0.01 (seconds; benchmark 1.7 takes a plain
#     number);
#   - otherwise it runs without arguments.
if(CCPLAN_BUILD_TESTS)
  foreach(src ${CCPLAN_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    # Editing a smoke-args line re-runs CMake.
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
    file(STRINGS ${src} smokeLines REGEX "^// smoke-args:")
    set(cases "")
    set(index 0)
    foreach(line IN LISTS smokeLines)
      string(REGEX REPLACE "^// smoke-args:(.*)$" "\\1" argText "${line}")
      string(STRIP "${argText}" argText)
      separate_arguments(args UNIX_COMMAND "${argText}")
      add_test(NAME bench_smoke.${name}.${index} COMMAND ${name} ${args}
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      list(APPEND cases bench_smoke.${name}.${index})
      math(EXPR index "${index} + 1")
    endforeach()
    if(NOT smokeLines)
      file(READ ${src} text)
      if(text MATCHES "BENCHMARK_MAIN|benchmark::Initialize")
        add_test(NAME bench_smoke.${name} COMMAND ${name} --benchmark_min_time=0.01
                 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      else()
        add_test(NAME bench_smoke.${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      endif()
      list(APPEND cases bench_smoke.${name})
    endif()
    if(cases)
      set_tests_properties(${cases} PROPERTIES LABELS "bench" TIMEOUT 600)
    endif()
  endforeach()
endif()

# bench_peers' OMPL benchmark logs have the structure OMPL's ompl_benchmark_statistics.py
# reads (tests/check_ompl_log.py runs it at a small count and parses every log).
if(CCPLAN_BUILD_TESTS AND TARGET bench_peers)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME bench_peers.ompl_log
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/check_ompl_log.py
                     --bench $<TARGET_FILE:bench_peers> --out ${CMAKE_CURRENT_BINARY_DIR}/peers_log_test
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(bench_peers.ompl_log PROPERTIES LABELS "bench" TIMEOUT 600)
  endif()
endif()
