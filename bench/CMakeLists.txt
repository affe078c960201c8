find_package(benchmark REQUIRED)
add_executable(armctl_bench
  control_bench.cpp
  fuzzy_bench.cpp
  lmi_bench.cpp
  model_bench.cpp
  sim_bench.cpp
)
target_link_libraries(armctl_bench PRIVATE armctl benchmark::benchmark_main)
