cmake_minimum_required(VERSION 3.10)
project(surf_agent)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag topic_tools std_msgs surf_msgs surf_core surf_sim surf_reward)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package(CATKIN_DEPENDS roscpp rosbag topic_tools std_msgs surf_msgs surf_core surf_sim surf_reward)

# The translating class (in process or split graph) and the clients of sim_node / reward_node.
add_library(surf_agent_driver STATIC src/experiment_driver.cpp src/remote_task.cpp src/remote_pixel_task.cpp src/remote_learner.cpp
            src/remote_coverage.cpp src/pixel_label_exchange.cpp)
target_compile_options(surf_agent_driver PRIVATE -Wall -Wextra)
# The learning-curve plot the agent draws at the end of a run (the source tree's script; Debian python3 + matplotlib).
get_filename_component(SURF_PLOT_SCRIPT "${CMAKE_CURRENT_SOURCE_DIR}/../scripts/lib/plot_runs.py" ABSOLUTE)
target_compile_definitions(surf_agent_driver PRIVATE SURF_PLOT_SCRIPT="${SURF_PLOT_SCRIPT}")
target_include_directories(surf_agent_driver PUBLIC src ${catkin_INCLUDE_DIRS})
target_link_libraries(surf_agent_driver ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(surf_agent_driver ${catkin_EXPORTED_TARGETS})

add_executable(experiment_driver src/experiment_driver_node.cpp)
add_executable(agent_node src/agent_node.cpp)
foreach(node experiment_driver agent_node)
  target_compile_options(${node} PRIVATE -Wall -Wextra)
  target_link_libraries(${node} surf_agent_driver)
endforeach()

install(TARGETS experiment_driver agent_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest_gtest(surf_agent_experiment_driver_test test/experiment_driver.test test/experiment_driver_test.cpp)
  target_compile_options(surf_agent_experiment_driver_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_agent_experiment_driver_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_agent_experiment_driver_test ${catkin_LIBRARIES})
  add_dependencies(surf_agent_experiment_driver_test ${catkin_EXPORTED_TARGETS} experiment_driver)
endif()
