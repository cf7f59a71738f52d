# A downstream project that knows finst only through its installed package.
cmake_minimum_required(VERSION 3.16)
project(finst_consumer C CXX)
find_package(finst 0.1 REQUIRED)
add_executable(finst_consumer main.cpp)
target_link_libraries(finst_consumer PRIVATE finst::finst)
