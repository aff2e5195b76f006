cmake_minimum_required(VERSION 3.10)
project(surf_teacher)

find_package(catkin REQUIRED COMPONENTS roscpp surf_msgs surf_core)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_python_setup()   # the surf_teacher Python package of the human teacher GUI (setup.py, src/surf_teacher)
catkin_package(CATKIN_DEPENDS roscpp surf_msgs surf_core)

add_executable(scripted_teacher_node src/scripted_teacher_node.cpp src/scripted_teacher_bridge.cpp)
target_compile_options(scripted_teacher_node PRIVATE -Wall -Wextra)
target_include_directories(scripted_teacher_node PRIVATE src ${catkin_INCLUDE_DIRS})
target_link_libraries(scripted_teacher_node ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(scripted_teacher_node ${catkin_EXPORTED_TARGETS})

install(TARGETS scripted_teacher_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/human_teacher DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest_gtest(surf_teacher_scripted_test test/scripted_teacher.test test/scripted_teacher_test.cpp)
  target_compile_options(surf_teacher_scripted_test PRIVATE -Wall -Wextra)
  target_include_directories(surf_teacher_scripted_test PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(surf_teacher_scripted_test ${catkin_LIBRARIES})
  add_dependencies(surf_teacher_scripted_test ${catkin_EXPORTED_TARGETS} scripted_teacher_node)
  # Human teacher GUI: the session / journal logic alone, then the whole GUI under Xvfb against a fake learner.
  add_rostest(test/human_teacher_session.test)
  add_rostest(test/human_teacher_gui.test)
endif()
