add_executable(finst_fig5 fig5_distances.cpp)
target_link_libraries(finst_fig5 PRIVATE finst::finst)
finst_target_warnings(finst_fig5)
