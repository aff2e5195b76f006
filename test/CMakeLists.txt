cmake_minimum_required(VERSION 3.10)
project(surf_integration_tests)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag surf_msgs surf_core surf_sim surf_agent surf_reward surf_teacher)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package()
catkin_install_python(PROGRAMS scripts/external_teacher_test.py scripts/fuzz_graph_test.py
                      scripts/netns_hosts_test.py scripts/fault_injection_test.py
                      scripts/coverage_fuzz_node.py scripts/pixel_resume_test.py
                      scripts/pixel_refusal_test.py
                      scripts/pixel_teacher_node.py scripts/pixel_teacher_test.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Integration tests across packages (each rostest starts its own master on a free port).
  add_rostest_gtest(surf_integration_sim_matches_core_test launch/sim_matches_core.test src/sim_matches_core_test.cpp)
  target_compile_options(surf_integration_sim_matches_core_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_integration_sim_matches_core_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_integration_sim_matches_core_test ${catkin_LIBRARIES} Eigen3::Eigen)
  add_dependencies(surf_integration_sim_matches_core_test ${catkin_EXPORTED_TARGETS})

  # Smoke runs through the split graph: bag contents and determinism against surf_run (one binary, three launches).
  # graph_export_check.cpp reads the exports with surf_reward's dataset reader (surf_reward_offline).
  add_executable(surf_integration_graph_run_test EXCLUDE_FROM_ALL src/graph_run_test.cpp src/graph_export_check.cpp)
  target_compile_options(surf_integration_graph_run_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_integration_graph_run_test PRIVATE SURF_RUN_EXE="$<TARGET_FILE:surf_run>"
                             TRAIN_OFFLINE_EXE="$<TARGET_FILE:train_offline>"
                             EXPORT_DATASET_EXE="$<TARGET_FILE:export_dataset>")
  target_include_directories(surf_integration_graph_run_test PRIVATE ${catkin_INCLUDE_DIRS} ${GTEST_INCLUDE_DIRS})
  target_link_libraries(surf_integration_graph_run_test surf_reward_offline ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(surf_integration_graph_run_test ${catkin_EXPORTED_TARGETS} surf_run agent_node reward_node sim_node
                   scripted_teacher_node train_offline export_dataset)
  add_dependencies(tests surf_integration_graph_run_test)
  # A recorded run replayed into a live reward_node (rosbag play, launch/replay.launch).
  add_rostest_gtest(surf_integration_replay_test launch/graph_replay.test src/replay_test.cpp)
  target_compile_options(surf_integration_replay_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_integration_replay_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_integration_replay_test ${catkin_LIBRARIES} Eigen3::Eigen)
  add_dependencies(surf_integration_replay_test ${catkin_EXPORTED_TARGETS} experiment_driver reward_node
                   scripted_teacher_node)
  add_rostest(launch/graph_external_teacher.test DEPENDENCIES agent_node reward_node sim_node)
  # Malformed input fired at the live nodes (issue 19).
  add_rostest(launch/graph_fuzz.test DEPENDENCIES agent_node reward_node sim_node reward_model_server)
  # Who may write into a run: a second "host" in a network namespace (root only, else skipped).
  add_rostest(launch/netns_hosts.test DEPENDENCIES agent_node reward_node sim_node)
  # Fault injection: each node killed at three seeded points, the whole launch stopped and resumed (issue 19).
  add_rostest(launch/fault_injection.test DEPENDENCIES agent_node reward_node sim_node scripted_teacher_node surf_run)
  add_rostest(launch/fault_injection_ppe.test DEPENDENCIES agent_node reward_node sim_node scripted_teacher_node surf_run)
  # observation = pixels: agent_node and sim_node killed in a DrQ-v2 run, which still equals the in-process one.
  add_rostest(launch/graph_pixel_resume.test DEPENDENCIES agent_node sim_node surf_run)
  add_rostest(launch/graph_pixel_teacher_refused.test DEPENDENCIES agent_node sim_node)
  add_rostest(launch/graph_pixel_human.test DEPENDENCIES agent_node sim_node)
  add_rostest(launch/graph_pixel_opposite.test DEPENDENCIES agent_node sim_node surf_run)
  add_rostest(launch/graph_human_teacher.test DEPENDENCIES agent_node reward_node sim_node)
  add_rostest(launch/graph_human_qpa.test DEPENDENCIES agent_node reward_node sim_node)  # issue 18: a human labels QPA
  add_rostest(launch/graph_human_ppe.test DEPENDENCIES agent_node reward_node sim_node)  # ... PPE (MDQ)
  add_rostest(launch/graph_human_mw.test DEPENDENCIES agent_node reward_node sim_node)   # issue 17: ... Meta-world
  add_rostest(launch/graph_replay_human.test DEPENDENCIES experiment_driver reward_node sim_node)
  add_rostest(launch/graph_teacher_restart.test DEPENDENCIES surf_integration_graph_run_test)
  add_rostest(launch/graph_reward_restart.test DEPENDENCIES surf_integration_graph_run_test)
  add_rostest(launch/graph_async.test DEPENDENCIES surf_integration_graph_run_test)
  add_rostest(launch/graph_async_ppe.test DEPENDENCIES surf_integration_graph_run_test)
  # Every scripts/* entry point from a fresh shell (env -i): issue 22.
  catkin_run_tests_target("scripts" "fresh_shell" "scripts-fresh_shell.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/fresh_shell_test.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-fresh_shell.xml"
    DEPENDENCIES surf_run)
  # scripts/experiment's exit status: 0 finished, the agent's code when it failed, 1 on Ctrl-C (roslaunch gives 0).
  catkin_run_tests_target("scripts" "experiment_exit" "scripts-experiment_exit.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/experiment_exit_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-experiment_exit.xml"
    DEPENDENCIES agent_node reward_node sim_node scripted_teacher_node)
  # train_offline --checkpoint: an in-process run's checkpoint trains the model its data log trains.
  catkin_run_tests_target("scripts" "train_offline_checkpoint" "scripts-train_offline_checkpoint.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/train_offline_checkpoint_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-train_offline_checkpoint.xml"
    DEPENDENCIES surf_run train_offline)
  # surf_state_coverage and scripts/lib/state_coverage.py: a run's visited and labelled states (issue 18 item 5).
  catkin_run_tests_target("scripts" "state_coverage" "scripts-state_coverage.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/state_coverage_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-state_coverage.xml"
    DEPENDENCIES surf_run surf_state_coverage)
  # scripts/lib/query_pool_best.py: the best episode a round could show, beside the final return (issue 18 item 5).
  catkin_run_tests_target("scripts" "query_pool_best" "scripts-query_pool_best.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/query_pool_best_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-query_pool_best.xml")
  # Every launch / rostest file is well-formed XML (a malformed one only shows as a missing result).
  catkin_run_tests_target("scripts" "launch_xml" "scripts-launch_xml.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/launch_xml_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-launch_xml.xml")
  # surf_run's polite stop on SIGINT / SIGTERM: a checkpoint at the step, a resume equal to the whole run.
  catkin_run_tests_target("scripts" "run_interrupt" "scripts-run_interrupt.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_interrupt_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-run_interrupt.xml"
    DEPENDENCIES surf_run)
  # scripts/lib/reward_accuracy.py: the per-round reward-model accuracy of the e2e report (issue 18 item 5).
  catkin_run_tests_target("scripts" "reward_accuracy" "scripts-reward_accuracy.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/reward_accuracy_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-reward_accuracy.xml")
  # scripts/multiseed --hours: a campaign stopped politely at its deadline, then resumed to its end.
  catkin_run_tests_target("scripts" "multiseed_deadline" "scripts-multiseed_deadline.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/multiseed_deadline_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-multiseed_deadline.xml"
    DEPENDENCIES surf_run)
  # scripts/bench e2e --report-only: the campaign table, JSON records and issue 18's target line.
  catkin_run_tests_target("scripts" "bench_e2e_report" "scripts-bench_e2e_report.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/bench_e2e_report_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-bench_e2e_report.xml"
    DEPENDENCIES surf_run surf_score_reward)
  # scripts/multiseed --order and --plan: the runs of a campaign in method-major or seed-major order.
  catkin_run_tests_target("scripts" "multiseed_order" "scripts-multiseed_order.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/multiseed_order_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-multiseed_order.xml"
    DEPENDENCIES surf_run)
  # scripts/multiseed stopped by hand (Ctrl-C, SIGTERM; also through bench e2e): every run checkpoints once, none is left.
  catkin_run_tests_target("scripts" "multiseed_stop" "scripts-multiseed_stop.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/multiseed_stop_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-multiseed_stop.xml"
    DEPENDENCIES surf_run)
  # Two multiseeds on one folder: a run another process holds is skipped, untouched.
  catkin_run_tests_target("scripts" "multiseed_lock" "scripts-multiseed_lock.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/multiseed_lock_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-multiseed_lock.xml"
    DEPENDENCIES surf_run)
  # surf_run locks its run folder: a resume or new run into a folder another process holds refuses, untouched.
  catkin_run_tests_target("scripts" "run_lock" "scripts-run_lock.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_lock_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-run_lock.xml"
    DEPENDENCIES surf_run)
  # scripts/multiseed and scripts/run survive an in-place edit of their file while they run.
  catkin_run_tests_target("scripts" "script_edit" "scripts-script_edit.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/script_edit_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-script_edit.xml"
    DEPENDENCIES surf_run)
  # Every C++ rostest node, run by hand without a ROS master, fails at once (surf_msgs/rostest_main.h).
  catkin_run_tests_target("scripts" "rostest_without_master" "scripts-rostest_without_master.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/rostest_without_master_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-rostest_without_master.xml"
    DEPENDENCIES surf_integration_graph_run_test surf_integration_replay_test surf_integration_sim_matches_core_test
                 surf_msgs_round_trip_test surf_reward_model_server_test surf_reward_train_offline_load_test
                 surf_sim_node_test surf_sim_pixel_frames_test surf_sim_render_and_tf_test surf_teacher_scripted_test
                 surf_teacher_scripted_fuzz_test surf_agent_experiment_driver_test)
  # scripts/lib/progress_report.py: where long runs stand, their rates and projections (issue 21 item 6).
  catkin_run_tests_target("scripts" "progress_report" "scripts-progress_report.xml"
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/scripts/progress_report_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-progress_report.xml")
  foreach(method sac pebble surf segment40_equal mw_window_open qpa surf_rune ppe pixel_sac pixel_surf
                 pixel_qpa pixel_external pixel_scripted_node)
    add_rostest(launch/graph_${method}.test DEPENDENCIES surf_integration_graph_run_test)
  endforeach()
endif()
