# Malformed input and damaged files (issue 19): fast gtests, no master. Included from surf_reward/CMakeLists.txt.
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(surf_reward_input_fuzz_test test/input_fuzz_test.cpp)
  target_compile_options(surf_reward_input_fuzz_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_input_fuzz_test PRIVATE
    SURF_CONFIG_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/../launch/config/experiment.yaml")
  target_link_libraries(surf_reward_input_fuzz_test surf_reward_conversion gtest_main ${catkin_LIBRARIES})

  catkin_add_gtest(surf_reward_learner_journal_corruption_test test/learner_journal_corruption_test.cpp
                   src/learner_journal.cpp)
  target_compile_options(surf_reward_learner_journal_corruption_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_reward_learner_journal_corruption_test PRIVATE src ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_reward_learner_journal_corruption_test gtest_main ${catkin_LIBRARIES})
endif()
