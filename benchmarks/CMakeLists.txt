find_package(benchmark REQUIRED)

add_executable(finst_bench_core bench_gaussian.cpp bench_gmm.cpp)
target_link_libraries(finst_bench_core PRIVATE finst::finst benchmark::benchmark_main)
finst_target_warnings(finst_bench_core)
finst_unity(finst_bench_core 2)

add_executable(finst_bench_sim bench_sim.cpp)
target_link_libraries(finst_bench_sim PRIVATE finst::finst benchmark::benchmark_main)
finst_target_warnings(finst_bench_sim)

# Against the stock PCL chain: PCL's filters and segmentation are the baseline.
find_package(PCL 1.10 REQUIRED COMPONENTS filters sample_consensus search kdtree segmentation)
add_executable(finst_bench_front_end bench_front_end.cpp bench_io.cpp)
target_link_libraries(finst_bench_front_end PRIVATE finst::finst benchmark::benchmark_main
  pcl_filters pcl_sample_consensus pcl_search pcl_kdtree pcl_segmentation)
target_compile_definitions(finst_bench_front_end PRIVATE FINST_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
target_include_directories(finst_bench_front_end PRIVATE "${PROJECT_SOURCE_DIR}/tests")  # the LCCP baseline
finst_target_warnings(finst_bench_front_end)
finst_unity(finst_bench_front_end 2)

add_executable(finst_bench_pipeline bench_pipeline.cpp)
target_link_libraries(finst_bench_pipeline PRIVATE finst::finst benchmark::benchmark_main)
target_include_directories(finst_bench_pipeline PRIVATE "${PROJECT_SOURCE_DIR}/tests")  # the long-run stream
finst_target_warnings(finst_bench_pipeline)
