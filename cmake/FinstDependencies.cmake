# The dependencies of finst::finst, found once here and repeated verbatim by
# finstConfig.cmake for consumers.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Only the PCL components finst's own code uses. PCL 1.13 has no PCL::PCL
# target; ${PCL_LIBRARIES} carries all of VTK and Boost and is never exported.
set(FINST_PCL_COMPONENTS common io)
find_package(PCL 1.10 REQUIRED COMPONENTS ${FINST_PCL_COMPONENTS})
set(FINST_PCL_TARGETS)
foreach(component IN LISTS FINST_PCL_COMPONENTS)
  list(APPEND FINST_PCL_TARGETS pcl_${component})
endforeach()

# Private, header-only: JSON for sequence.json, run.json, metrics.json.
find_package(nlohmann_json 3.10 REQUIRED)
