cmake_minimum_required(VERSION 3.10)
project(surf_agent)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag std_msgs surf_msgs surf_core)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package(CATKIN_DEPENDS roscpp rosbag std_msgs surf_msgs surf_core)

add_executable(experiment_driver src/experiment_driver_node.cpp src/experiment_driver.cpp)
target_compile_options(experiment_driver PRIVATE -Wall -Wextra)
target_include_directories(experiment_driver PRIVATE src ${catkin_INCLUDE_DIRS})
target_link_libraries(experiment_driver ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(experiment_driver ${catkin_EXPORTED_TARGETS})

install(TARGETS experiment_driver RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest_gtest(surf_agent_experiment_driver_test test/experiment_driver.test test/experiment_driver_test.cpp)
  target_compile_options(surf_agent_experiment_driver_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_agent_experiment_driver_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_agent_experiment_driver_test ${catkin_LIBRARIES})
  add_dependencies(surf_agent_experiment_driver_test ${catkin_EXPORTED_TARGETS} experiment_driver)
endif()
