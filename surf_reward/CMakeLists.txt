cmake_minimum_required(VERSION 3.10)
project(surf_reward)

# surf_sim: its header-only SimState conversion (run_data_folder.cpp).
find_package(catkin REQUIRED COMPONENTS roscpp rosbag std_msgs surf_msgs surf_core surf_sim)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package(INCLUDE_DIRS include LIBRARIES surf_reward_conversion
               CATKIN_DEPENDS roscpp rosbag std_msgs surf_msgs surf_core surf_sim)

# surf_core data <-> surf_msgs (queries, labels, transitions, reward-model snapshots); used by agent_node too.
add_library(surf_reward_conversion src/message_conversion.cpp src/coverage_model_conversion.cpp)
target_compile_options(surf_reward_conversion PRIVATE -Wall -Wextra)
target_include_directories(surf_reward_conversion PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(surf_reward_conversion ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(surf_reward_conversion ${catkin_EXPORTED_TARGETS})

add_executable(reward_model_server src/reward_model_server_node.cpp src/reward_model_server.cpp)
target_compile_options(reward_model_server PRIVATE -Wall -Wextra)
target_include_directories(reward_model_server PRIVATE src ${catkin_INCLUDE_DIRS})
target_link_libraries(reward_model_server ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(reward_model_server ${catkin_EXPORTED_TARGETS})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/reward_node.cpp)
  add_executable(reward_node src/reward_node.cpp src/reward_learner_bridge.cpp src/learner_journal.cpp src/episode_state_log.cpp
                 src/transition_replay.cpp src/replay_overrides.cpp src/learner_progress_publisher.cpp
                 src/reward_learner_restart.cpp src/coverage_model_publisher.cpp)
  target_compile_options(reward_node PRIVATE -Wall -Wextra)
  target_include_directories(reward_node PRIVATE src ${catkin_INCLUDE_DIRS})
  target_link_libraries(reward_node surf_reward_conversion ${catkin_LIBRARIES} Eigen3::Eigen)
  add_dependencies(reward_node ${catkin_EXPORTED_TARGETS})
  install(TARGETS reward_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

# The offline trainer from bags (its own file, so its targets and tests live next to its sources).
include(cmake/train_offline.cmake OPTIONAL)
# The HDF5 dataset export and its tests (issue 20; needs the library of train_offline.cmake).
include(cmake/export_dataset.cmake OPTIONAL)
# Fuzzed input and damaged journals (issue 19).
include(cmake/robustness_tests.cmake)

install(TARGETS reward_model_server surf_reward_conversion
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION} LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/surf_reward/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest_gtest(surf_reward_model_server_test test/reward_model_server.test test/reward_model_server_test.cpp)
  target_compile_options(surf_reward_model_server_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_model_server_test PRIVATE
    SURF_CONFIG_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/../launch/config/experiment.yaml")
  target_include_directories(surf_reward_model_server_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_reward_model_server_test ${catkin_LIBRARIES})
  add_dependencies(surf_reward_model_server_test ${catkin_EXPORTED_TARGETS} reward_model_server)

  # Conversions (no master needed).
  catkin_add_gtest(surf_reward_message_conversion_test test/message_conversion_test.cpp)
  target_compile_options(surf_reward_message_conversion_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_message_conversion_test PRIVATE
    SURF_CONFIG_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/../launch/config/experiment.yaml")
  target_link_libraries(surf_reward_message_conversion_test surf_reward_conversion gtest_main ${catkin_LIBRARIES})

  # The reward node's per-episode state files (no master needed).
  catkin_add_gtest(surf_reward_episode_state_log_test test/episode_state_log_test.cpp src/episode_state_log.cpp)
  target_compile_options(surf_reward_episode_state_log_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_reward_episode_state_log_test PRIVATE src ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_reward_episode_state_log_test gtest_main ${catkin_LIBRARIES})

  # reward_node's ~config_overrides rules (replay.launch set:=...; no master needed).
  catkin_add_gtest(surf_reward_replay_overrides_test test/replay_overrides_test.cpp src/replay_overrides.cpp)
  target_compile_options(surf_reward_replay_overrides_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_reward_replay_overrides_test PRIVATE src)
  target_link_libraries(surf_reward_replay_overrides_test gtest_main)
endif()
