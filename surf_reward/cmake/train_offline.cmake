# train_offline: reward training from bags (issue 6). Included from surf_reward/CMakeLists.txt, in its scope.

# The bag reader, the HDF5 dataset reader / writer (issue 20, docs/datasets.md) and the trainer, shared by the
# tools and their tests. HDF5: Debian's libhdf5-dev (C API).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(surf_reward_offline src/bag_dataset.cpp src/bag_dataset_build.cpp src/bag_dataset_checkpoint.cpp
            src/offline_trainer.cpp
            src/h5_io.cpp src/dataset_h5.cpp src/dataset_h5_write.cpp src/dataset_h5_read.cpp src/run_data_folder.cpp)
target_compile_options(surf_reward_offline PRIVATE -Wall -Wextra)
target_include_directories(surf_reward_offline PUBLIC src include ${catkin_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(surf_reward_offline PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(surf_reward_offline surf_reward_conversion ${catkin_LIBRARIES} Eigen3::Eigen ${HDF5_C_LIBRARIES})
add_dependencies(surf_reward_offline ${catkin_EXPORTED_TARGETS})

add_executable(train_offline src/train_offline.cpp)
target_compile_options(train_offline PRIVATE -Wall -Wextra)
target_link_libraries(train_offline surf_reward_offline)
install(TARGETS train_offline surf_reward_offline
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION} LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Fixture bags written by the tests (walker-walk episodes, oracle labels).
  add_library(surf_reward_offline_fixture STATIC test/train_offline_fixture.cpp)
  target_compile_options(surf_reward_offline_fixture PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_offline_fixture PUBLIC
    SURF_CONFIG_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/../launch/config/experiment.yaml")
  target_link_libraries(surf_reward_offline_fixture surf_reward_offline)

  # Reading, training, output and every error case, plus the command line; no master.
  catkin_add_gtest(surf_reward_train_offline_test test/train_offline_test.cpp test/train_offline_morse_test.cpp
                 test/train_offline_qpa_test.cpp)
  target_compile_options(surf_reward_train_offline_test PRIVATE -Wall -Wextra)
  target_compile_definitions(surf_reward_train_offline_test PRIVATE
    TRAIN_OFFLINE_BIN="$<TARGET_FILE:train_offline>")
  target_link_libraries(surf_reward_train_offline_test surf_reward_offline_fixture gtest_main)
  add_dependencies(surf_reward_train_offline_test train_offline)

  # The folder train_offline writes is loaded by the real reward_model_server (~load, ~predict).
  add_rostest_gtest(surf_reward_train_offline_load_test test/train_offline_load.test
                    test/train_offline_load_test.cpp)
  target_compile_options(surf_reward_train_offline_load_test PRIVATE -Wall -Wextra)
  target_link_libraries(surf_reward_train_offline_load_test surf_reward_offline_fixture)
  add_dependencies(surf_reward_train_offline_load_test reward_model_server)
endif()
