# Experiments behind the library's defaults (docs/planning.md, "Choosing the defaults"). The
# tuning tool shares the benchmarks' problem suite (bench/problem_suite.hpp, header-only).
add_executable(tune_irrt tune_irrt.cpp)
target_link_libraries(tune_irrt PRIVATE ccplan CLI11::CLI11 ccplan_warnings)
target_include_directories(tune_irrt PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(tune_irrt PRIVATE CCPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
