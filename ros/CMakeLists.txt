# The ROS 1 node finst_node (package finst_ros), built with plain CMake against
# Debian's ROS packages (libroscpp-dev, libsensor-msgs-dev,
# libvisualization-msgs-dev, libstd-msgs-dev): no catkin workspace. Installs
# lib/finst_ros/finst_node and share/finst_ros/{package.xml,launch,rviz};
# roslaunch finds the package through ROS_PACKAGE_PATH=<prefix>/share
# (docs/ros.md).
find_package(roscpp QUIET)
find_package(sensor_msgs QUIET)
find_package(visualization_msgs QUIET)
find_package(std_msgs QUIET)
if(NOT (roscpp_FOUND AND sensor_msgs_FOUND AND visualization_msgs_FOUND AND std_msgs_FOUND))
  message(STATUS "finst: libroscpp-dev, libsensor-msgs-dev, libvisualization-msgs-dev or libstd-msgs-dev missing; "
                 "finst_node is not built")
  return()
endif()
# rosconsole's CMake file names the package of every log line after the project: finst_ros.
remove_definitions(-DROS_PACKAGE_NAME=\"${PROJECT_NAME}\")
add_definitions(-DROS_PACKAGE_NAME=\"finst_ros\")

# The message conversions, apart from the node so that a test reaches them without a ROS master.
add_library(finst_ros_messages STATIC src/cloud_message.cpp)
target_include_directories(finst_ros_messages PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_include_directories(finst_ros_messages SYSTEM PUBLIC
  ${roscpp_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${visualization_msgs_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS})
target_link_libraries(finst_ros_messages PUBLIC finst::finst finst_cli_core
  ${sensor_msgs_LIBRARIES} ${visualization_msgs_LIBRARIES} ${std_msgs_LIBRARIES})
finst_target_warnings(finst_ros_messages)

# Under the sanitizers only the conversions (which read whatever bytes a message brings) and
# their tests: the node and its bag test run in the Release build.
if(NOT FINST_SANITIZE)
  add_executable(finst_node src/finst_node.cpp)
  target_link_libraries(finst_node PRIVATE finst_ros_messages ${roscpp_LIBRARIES})
  finst_target_warnings(finst_node)

  set(FINST_ROS_SHARE "${CMAKE_INSTALL_DATADIR}/finst_ros")
  install(TARGETS finst_node RUNTIME DESTINATION "${CMAKE_INSTALL_LIBDIR}/finst_ros")
  install(FILES package.xml DESTINATION "${FINST_ROS_SHARE}")
  install(DIRECTORY launch rviz DESTINATION "${FINST_ROS_SHARE}")
  # roslaunch looks for a node's executable inside its package folder: a link there to lib/finst_ros/.
  install(CODE "
    set(link \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${FINST_ROS_SHARE}/finst_node\")
    file(REMOVE \"\${link}\")
    file(CREATE_LINK \"../../${CMAKE_INSTALL_LIBDIR}/finst_ros/finst_node\" \"\${link}\" SYMBOLIC)
    message(STATUS \"Installing: \${link}\")")
endif()

if(FINST_BUILD_TESTS)
  add_subdirectory(tests)
endif()
