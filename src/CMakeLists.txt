# surf_core: the ROS-free core library (networks, SAC, reward learning, teachers, MuJoCo tasks, rendering, loop).
# Dual mode: a catkin package inside the workspace, or a plain CMake project (`cmake -S src -B build-core`).
cmake_minimum_required(VERSION 3.10)
project(surf_core CXX C)

option(SURF_NATIVE "Compile with -march=native (uses this CPU's AVX-512 / BF16 instructions)" ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

set(OpenGL_GL_PREFERENCE GLVND)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
# Debian's dnnl-config.cmake demands OpenCL (its GPU runtime); the CPU engine needs only the library and headers.
find_library(SURF_DNNL_LIBRARY NAMES dnnl REQUIRED)
find_path(SURF_DNNL_INCLUDE_DIR NAMES oneapi/dnnl/dnnl.hpp REQUIRED)
add_library(surf_dnnl INTERFACE)
target_link_libraries(surf_dnnl INTERFACE ${SURF_DNNL_LIBRARY})
target_include_directories(surf_dnnl SYSTEM INTERFACE ${SURF_DNNL_INCLUDE_DIR})
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

set(SURF_CATKIN OFF)
if(CATKIN_TOPLEVEL OR DEFINED CATKIN_DEVEL_PREFIX)
  set(SURF_CATKIN ON)
  find_package(catkin REQUIRED)
endif()

set(SURF_WARNINGS -Wall -Wextra)
set(SURF_ARCH_FLAGS "")
if(SURF_NATIVE)
  set(SURF_ARCH_FLAGS -march=native)
endif()
# Where the core finds its MuJoCo model files when SURF_MODEL_DIR is not set in the environment.
set(SURF_MODEL_DIR_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/models")
# The shipped experiment defaults (single source: launch/config/experiment.yaml); SURF_CONFIG overrides at run time.
get_filename_component(SURF_CONFIG_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/../launch/config/experiment.yaml" ABSOLUTE)

# One shared library per module folder: surf_<module> from <module>/*.cpp, linked to the modules it builds on.
# A module without sources yet is skipped. Public headers live in include/surf/<module>/ and must not include
# MuJoCo or oneDNN headers (keeps downstream builds light); Eigen is allowed.
set(SURF_MODULES common tasks render nn rl teacher reward loop)
set(SURF_DEPS_common "")
set(SURF_DEPS_tasks common)
set(SURF_DEPS_render tasks)
set(SURF_DEPS_nn common)
set(SURF_DEPS_rl nn)
set(SURF_DEPS_teacher common)
set(SURF_DEPS_reward nn teacher)
set(SURF_DEPS_loop rl reward teacher tasks render)
set(SURF_EXT_common Eigen3::Eigen Threads::Threads)
set(SURF_EXT_tasks mujoco::mujoco)
set(SURF_EXT_render mujoco::mujoco PNG::PNG PkgConfig::OSMESA)
set(SURF_EXT_nn surf_dnnl)
set(SURF_EXT_loop yaml-cpp)
set(SURF_LIBRARIES "")
foreach(module ${SURF_MODULES})
  file(GLOB module_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp")
  if(NOT module_sources)
    continue()
  endif()
  add_library(surf_${module} SHARED ${module_sources})
  target_include_directories(surf_${module} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_include_directories(surf_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(surf_${module} PRIVATE ${SURF_WARNINGS})
  # PUBLIC: code that links the library must use the same -march, or Eigen's heap alignment (64 bytes with
  # AVX-512) differs across the boundary and frees crash.
  target_compile_options(surf_${module} PUBLIC ${SURF_ARCH_FLAGS})
  target_compile_definitions(surf_${module} PRIVATE SURF_MODEL_DIR_DEFAULT="${SURF_MODEL_DIR_DEFAULT}"
    SURF_CONFIG_DEFAULT="${SURF_CONFIG_DEFAULT}")
  target_link_libraries(surf_${module} PUBLIC Eigen3::Eigen Threads::Threads ${SURF_EXT_${module}})
  foreach(dep ${SURF_DEPS_${module}})
    if(TARGET surf_${dep})
      target_link_libraries(surf_${module} PUBLIC surf_${dep})
    endif()
  endforeach()
  list(INSERT SURF_LIBRARIES 0 surf_${module})  # dependents first, for static-style link order
endforeach()

if(SURF_CATKIN)
  catkin_package(
    INCLUDE_DIRS include
    LIBRARIES ${SURF_LIBRARIES}
    DEPENDS EIGEN3)
endif()

# Command-line tools (tools/<name>.cpp -> surf_<name>) and benchmarks (bench/bench_<name>.cpp -> surf_bench_<name>).
file(GLOB SURF_TOOL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp")
file(GLOB SURF_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp")
set(SURF_EXECUTABLES "")
foreach(source ${SURF_TOOL_SOURCES} ${SURF_BENCH_SOURCES})
  get_filename_component(stem ${source} NAME_WE)
  set(target surf_${stem})
  add_executable(${target} ${source})
  target_compile_options(${target} PRIVATE ${SURF_WARNINGS} ${SURF_ARCH_FLAGS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} ${SURF_LIBRARIES})
  list(APPEND SURF_EXECUTABLES ${target})
endforeach()

# Tests: every test/<module>_<name>_test.cpp is one gtest binary, surf_core_<module>_<name>_test, linked to
# surf_<module> (and so to what that module builds on). Internal headers (module folders) are visible to tests.
file(GLOB SURF_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp")
function(surf_configure_test target)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE ${SURF_WARNINGS} ${SURF_ARCH_FLAGS})
  target_compile_definitions(${target} PRIVATE SURF_MODEL_DIR_DEFAULT="${SURF_MODEL_DIR_DEFAULT}"
    SURF_CONFIG_DEFAULT="${SURF_CONFIG_DEFAULT}" SURF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  get_filename_component(stem ${target} NAME)
  string(REGEX REPLACE "^surf_core_([a-z]+)_.*$" "\\1" module "${stem}")
  if(NOT TARGET surf_${module})
    message(FATAL_ERROR "test ${stem}: its name must start with a module that has sources (${SURF_MODULES})")
  endif()
  target_link_libraries(${target} surf_${module} ${SURF_EXT_${module}})
endfunction()

if(SURF_CATKIN)
  if(CATKIN_ENABLE_TESTING)
    foreach(source ${SURF_TEST_SOURCES})
      get_filename_component(stem ${source} NAME_WE)
      catkin_add_gtest(surf_core_${stem} ${source})
      surf_configure_test(surf_core_${stem})
      target_link_libraries(surf_core_${stem} ${GTEST_MAIN_LIBRARIES})
    endforeach()
  endif()
  install(TARGETS ${SURF_LIBRARIES} ${SURF_EXECUTABLES}
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(DIRECTORY include/surf/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION}/surf)
  install(DIRECTORY models/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/models OPTIONAL)
else()
  include(CTest)
  if(BUILD_TESTING)
    find_package(GTest REQUIRED)
    foreach(source ${SURF_TEST_SOURCES})
      get_filename_component(stem ${source} NAME_WE)
      add_executable(surf_core_${stem} ${source})
      surf_configure_test(surf_core_${stem})
      target_link_libraries(surf_core_${stem} GTest::gtest GTest::gtest_main)
      add_test(NAME surf_core_${stem} COMMAND surf_core_${stem})
      set_tests_properties(surf_core_${stem} PROPERTIES TIMEOUT 1200)
    endforeach()
  endif()
  install(TARGETS ${SURF_LIBRARIES} ${SURF_EXECUTABLES} LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
  install(DIRECTORY include/surf/ DESTINATION include/surf)
  install(DIRECTORY models/ DESTINATION share/surf_core/models OPTIONAL)
endif()
