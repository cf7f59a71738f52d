find_package(benchmark REQUIRED)

add_executable(finst_bench_core bench_gaussian.cpp)
target_link_libraries(finst_bench_core PRIVATE finst::finst benchmark::benchmark_main)
finst_target_warnings(finst_bench_core)

add_executable(finst_bench_sim bench_sim.cpp)
target_link_libraries(finst_bench_sim PRIVATE finst::finst benchmark::benchmark_main)
finst_target_warnings(finst_bench_sim)
