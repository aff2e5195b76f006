# export_dataset: runs' bags -> one HDF5 dataset (issue 20, docs/datasets.md). Included from
# surf_reward/CMakeLists.txt after train_offline.cmake, in its scope (surf_reward_offline holds the format code).

add_executable(export_dataset src/export_dataset.cpp)
target_compile_options(export_dataset PRIVATE -Wall -Wextra)
target_link_libraries(export_dataset surf_reward_offline)
install(TARGETS export_dataset RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/surf_dataset.py scripts/dataset_pairs_example.py
        DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Export, the way back (train_offline --dataset gives the bag's model), every format error, the command line
  # and the Python reader; no master.
  catkin_add_gtest(surf_reward_dataset_h5_test test/dataset_h5_test.cpp test/dataset_h5_errors_test.cpp)
  target_compile_options(surf_reward_dataset_h5_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_dataset_h5_test PRIVATE
    EXPORT_DATASET_BIN="$<TARGET_FILE:export_dataset>"
    TRAIN_OFFLINE_BIN="$<TARGET_FILE:train_offline>"
    SURF_DATASET_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
  target_link_libraries(surf_reward_dataset_h5_test surf_reward_offline_fixture gtest_main)
  add_dependencies(surf_reward_dataset_h5_test export_dataset train_offline)

  # An in-process run's data log (surf_run --record-data) exported and trained from; no master.
  catkin_add_gtest(surf_reward_run_data_folder_test test/run_data_folder_test.cpp)
  target_compile_options(surf_reward_run_data_folder_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_run_data_folder_test PRIVATE
    EXPORT_DATASET_BIN="$<TARGET_FILE:export_dataset>"
    TRAIN_OFFLINE_BIN="$<TARGET_FILE:train_offline>")
  target_link_libraries(surf_reward_run_data_folder_test surf_reward_offline_fixture gtest_main)
  add_dependencies(surf_reward_run_data_folder_test export_dataset train_offline)
endif()
