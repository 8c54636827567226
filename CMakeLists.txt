cmake_minimum_required(VERSION 3.22)  # Debian 12 ships 3.25
project(rovar VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROVAR_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(ROVAR_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(ROVAR_WITH_TORCH "Build the learned models with libtorch" ON)
option(ROVAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROVAR_FUZZ "Build only the libFuzzer harnesses of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The fuzz build compiles its few io sources itself and needs nothing else of the project.
if(ROVAR_FUZZ)
  find_package(yaml-cpp REQUIRED)
  add_subdirectory(tests/fuzz)
  return()
endif()
find_package(Ceres REQUIRED)
find_package(octomap REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d ml)
if(ROVAR_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()

# Warnings and sanitizers are set per target (STYLE.md section 7), never globally.
function(rovar_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(ROVAR_SANITIZE)
    # -g1: the line tables a sanitizer's report needs (file:line of each frame, inlined
    # ones too), not the full debug information, which took a third of its build time.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined -g1)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
    # Eigen drops its "glibc malloc is 16-byte aligned" assumption under ASan and then
    # frees with its own aligned allocator; Debian's (unsanitized) Ceres keeps it. Eigen
    # matrices allocated in libceres and freed here (ceres::GradientChecker::ProbeResults)
    # would be freed the wrong way: keep the assumption, as libceres does.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endfunction()

# --- rovar_factors: header-only Ceres cost functors ------------------------------
add_library(rovar_factors INTERFACE)
add_library(rovar::factors ALIAS rovar_factors)
target_include_directories(rovar_factors INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(rovar_factors INTERFACE Ceres::ceres Eigen3::Eigen)
target_compile_features(rovar_factors INTERFACE cxx_std_17)

# --- rovar_core: io, rf, vo, sim, graph, baselines, eval -------------------------
add_library(rovar_core STATIC)
add_library(rovar::core ALIAS rovar_core)
rovar_target_defaults(rovar_core)
target_include_directories(rovar_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(rovar_core PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(rovar_core SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
# OpenCV is public: the camera front end and renderer take and give cv::Mat images.
target_link_libraries(rovar_core
  PUBLIC rovar_factors Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE yaml-cpp ${OCTOMAP_LIBRARIES})
target_include_directories(rovar_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The graph first: its factor table (the six builders in one file, the longest compile)
# then starts the build instead of ending it alone on one core while everything waits.
add_subdirectory(src/graph)
add_subdirectory(src/io)
add_subdirectory(src/sim)
add_subdirectory(src/eval)
add_subdirectory(src/vo)
add_subdirectory(src/rf)
add_subdirectory(src/baselines)

# --- rovar_learned: libtorch models, optional ------------------------------------
add_subdirectory(learned)

# --- rovar_trackers: the Tracker interface, the registry and the trackers ---------
add_subdirectory(src/trackers)
add_subdirectory(src/experiments)

# --- the rovar command-line tool -------------------------------------------------
add_subdirectory(src/apps)

if(ROVAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROVAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
