# A consumer that forgets to enable C: finstConfig.cmake must refuse clearly.
cmake_minimum_required(VERSION 3.16)
project(finst_consumer_cxx_only CXX)
find_package(finst 0.1 REQUIRED)
