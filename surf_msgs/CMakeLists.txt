cmake_minimum_required(VERSION 3.10)
project(surf_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs sensor_msgs roscpp rostest)

add_message_files(FILES SimState.msg Segment.msg SegmentPairQuery.msg PreferenceLabel.msg QueryRound.msg ExperimentStatus.msg EvaluationResult.msg FeedbackRoundResult.msg Transition.msg RewardModel.msg RewardLearnerStatus.msg RewardLearnerProgress.msg CoverageModel.msg PixelSettings.msg PixelFrame.msg)
add_service_files(FILES EnvInfo.srv EnvReset.srv EnvStep.srv SubmitLabels.srv PredictReward.srv LoadRewardModel.srv AddTransitions.srv RunFeedbackRound.srv RenderSegment.srv RestoreState.srv EnvResetPixels.srv EnvStepPixels.srv)
generate_messages(DEPENDENCIES std_msgs sensor_msgs)

# include/: the header-only helpers every node shares (parameters, the run's configuration).
catkin_package(INCLUDE_DIRS include CATKIN_DEPENDS message_runtime std_msgs sensor_msgs roscpp)
install(DIRECTORY include/surf_msgs/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # roscpp <-> rospy round trip of a query and a label (test/round_trip.test).
  add_rostest_gtest(surf_msgs_round_trip_test test/round_trip.test test/round_trip_test.cpp)
  target_compile_options(surf_msgs_round_trip_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_msgs_round_trip_test PRIVATE include ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_msgs_round_trip_test ${catkin_LIBRARIES})
  add_dependencies(surf_msgs_round_trip_test ${PROJECT_NAME}_generate_messages_cpp)
endif()
