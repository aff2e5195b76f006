cmake_minimum_required(VERSION 3.10)
project(surf_sim)

find_package(catkin REQUIRED COMPONENTS roscpp rosgraph_msgs surf_msgs surf_core)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package(CATKIN_DEPENDS roscpp rosgraph_msgs surf_msgs surf_core)

add_executable(sim_node src/sim_node.cpp src/sim_server.cpp)
target_compile_options(sim_node PRIVATE -Wall -Wextra)
target_include_directories(sim_node PRIVATE src ${catkin_INCLUDE_DIRS})
target_link_libraries(sim_node ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(sim_node ${catkin_EXPORTED_TARGETS})

install(TARGETS sim_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest_gtest(surf_sim_node_test test/sim_node.test test/sim_node_test.cpp)
  target_compile_options(surf_sim_node_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_sim_node_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_sim_node_test ${catkin_LIBRARIES})
  add_dependencies(surf_sim_node_test ${catkin_EXPORTED_TARGETS} sim_node)
endif()
