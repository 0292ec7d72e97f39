# Experiments behind the library's defaults (README, "Choosing Delta, T1, T2").
add_executable(tune_irrt tune_irrt.cpp)
target_link_libraries(tune_irrt PRIVATE ccplan CLI11::CLI11 ccplan_warnings)
