# A downstream project: finst found as an installed package, nothing else.
#   cmake -S examples/minimal -B build/minimal -DCMAKE_PREFIX_PATH=<finst prefix>
#   cmake --build build/minimal && build/minimal/finst_minimal <folder of PCD frames>
cmake_minimum_required(VERSION 3.16)
project(finst_minimal C CXX)  # C: PCL's VTK dependency needs it
find_package(finst 0.1 REQUIRED)
add_executable(finst_minimal main.cpp)
target_link_libraries(finst_minimal PRIVATE finst::finst)
