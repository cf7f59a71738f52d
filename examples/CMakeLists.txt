add_executable(finst_fig5 fig5_distances.cpp)
target_link_libraries(finst_fig5 PRIVATE finst::finst)
finst_target_warnings(finst_fig5)

find_package(PCL 1.10 REQUIRED COMPONENTS segmentation)
add_executable(finst_mosd_segmentation mosd_segmentation.cpp)
target_link_libraries(finst_mosd_segmentation PRIVATE finst::finst pcl_segmentation)
target_include_directories(finst_mosd_segmentation PRIVATE "${PROJECT_SOURCE_DIR}/tests")  # the LCCP baseline
finst_target_warnings(finst_mosd_segmentation)

add_executable(finst_mosd_sequence mosd_sequence.cpp)
target_link_libraries(finst_mosd_sequence PRIVATE finst::finst)
finst_target_warnings(finst_mosd_sequence)

find_package(Threads REQUIRED)
add_executable(finst_stream stream_latency.cpp)
target_link_libraries(finst_stream PRIVATE finst::finst Threads::Threads)
finst_target_warnings(finst_stream)
