cmake_minimum_required(VERSION 3.10)
project(surf_integration_tests)

find_package(catkin REQUIRED COMPONENTS roscpp surf_msgs surf_core surf_sim)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Integration tests across packages (each rostest starts its own master on a free port).
  add_rostest_gtest(surf_integration_sim_matches_core_test launch/sim_matches_core.test src/sim_matches_core_test.cpp)
  target_compile_options(surf_integration_sim_matches_core_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_integration_sim_matches_core_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_integration_sim_matches_core_test ${catkin_LIBRARIES} Eigen3::Eigen)
  add_dependencies(surf_integration_sim_matches_core_test ${catkin_EXPORTED_TARGETS})
endif()
