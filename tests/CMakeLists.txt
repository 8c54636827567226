find_package(GTest REQUIRED)
include(GoogleTest)

# Test helpers shared by every module's tests (tests/testing/).
add_library(rovar_testing STATIC testing/temp_dir.cpp testing/jacobian_check.cpp
            testing/expect_yaml_error.cpp)
rovar_target_defaults(rovar_testing)
target_include_directories(rovar_testing PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(rovar_testing PUBLIC rovar_core GTest::gtest)
target_compile_definitions(rovar_testing PUBLIC
  ROVAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROVAR_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

# rovar_add_test(NAME SOURCE...) : one gtest executable on rovar_core, discovered by ctest.
# Tests of the trackers or the learned part link those targets themselves (libtorch is
# slow to load, so the core tests stay free of it).
function(rovar_add_test name)
  add_executable(${name} ${ARGN})
  rovar_target_defaults(${name})
  target_link_libraries(${name} PRIVATE rovar_testing GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(eval)
add_subdirectory(vo)
add_subdirectory(rf)
add_subdirectory(baselines)
add_subdirectory(graph)
add_subdirectory(trackers)
add_subdirectory(learned)
add_subdirectory(apps)
add_subdirectory(factors)
