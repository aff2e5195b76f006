cmake_minimum_required(VERSION 3.10)
project(surf_reward)

find_package(catkin REQUIRED COMPONENTS roscpp surf_msgs surf_core)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package(CATKIN_DEPENDS roscpp surf_msgs surf_core)

add_executable(reward_model_server src/reward_model_server_node.cpp src/reward_model_server.cpp)
target_compile_options(reward_model_server PRIVATE -Wall -Wextra)
target_include_directories(reward_model_server PRIVATE src ${catkin_INCLUDE_DIRS})
target_link_libraries(reward_model_server ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(reward_model_server ${catkin_EXPORTED_TARGETS})

install(TARGETS reward_model_server RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest_gtest(surf_reward_model_server_test test/reward_model_server.test test/reward_model_server_test.cpp)
  target_compile_options(surf_reward_model_server_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_model_server_test PRIVATE
    SURF_CONFIG_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/../launch/config/experiment.yaml")
  target_include_directories(surf_reward_model_server_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_reward_model_server_test ${catkin_LIBRARIES})
  add_dependencies(surf_reward_model_server_test ${catkin_EXPORTED_TARGETS} reward_model_server)
endif()
