find_package(GTest REQUIRED)
include(GoogleTest)

# The message conversions on hand-made messages.
add_executable(finst_ros_tests test_ros_messages.cpp)
target_link_libraries(finst_ros_tests PRIVATE finst_ros_messages GTest::gtest_main)
finst_target_warnings(finst_ros_tests)
gtest_discover_tests(finst_ros_tests DISCOVERY_TIMEOUT 60)

# The installed node in a ROS graph: a bag of a finst sim sequence played to it
# through roslaunch from the staged install, against a roscore of its own on a
# free loopback port; its labels must equal finst run's. Needs Debian's rospy,
# rosbag, roslaunch and sensor_msgs for Python, and the finst Python module (it
# reads the frames). Every process it starts is stopped by its process group.
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import rospy, rosbag, roslaunch, rosgraph, sensor_msgs.msg, std_msgs.msg, visualization_msgs.msg, numpy"
                RESULT_VARIABLE finst_ros_test_deps OUTPUT_QUIET ERROR_QUIET)
find_program(FINST_ROSCORE roscore)
if(NOT TARGET finst_node)
  # the sanitizer build: the conversions alone
elseif(finst_ros_test_deps EQUAL 0 AND FINST_ROSCORE AND TARGET finst_python)
  add_test(NAME ros.bag
           COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/bag_test.py"
             --finst "$<TARGET_FILE:finst_cli>" --prefix "${PROJECT_BINARY_DIR}/tests/staging"
             --scratch "${CMAKE_CURRENT_BINARY_DIR}/bag_test")
  set_tests_properties(ros.bag PROPERTIES FIXTURES_REQUIRED finst_staged TIMEOUT 400
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:finst_python>")
else()
  message(STATUS "finst: the ROS bag test needs python3-rospy, python3-rosbag, python3-roslaunch, "
                 "python3-sensor-msgs, python3-visualization-msgs and the Python module; it is not run")
endif()
