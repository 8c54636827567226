# libFuzzer harnesses for rovar's readers and the stream line parser (ROVAR_FUZZ=ON, clang
# only; scripts/fuzz.sh builds and runs them). The io sources they reach are compiled here
# into one instrumented static library instead of linking rovar_core, which would pull in
# Ceres, OpenCV, OctoMap and libtorch.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROVAR_FUZZ needs clang's libFuzzer: configure with CXX=clang++")
endif()

# Coverage instrumentation (no libFuzzer main) for the library, the full runtime for the
# harnesses. UB aborts instead of printing and going on, so libFuzzer reports it.
set(ROVAR_FUZZ_COMPILE_OPTIONS
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g -O1 -Wall -Wextra)
set(ROVAR_FUZZ_LINK_OPTIONS -fsanitize=fuzzer,address,undefined)

add_library(rovar_fuzz_io STATIC
  ${PROJECT_SOURCE_DIR}/src/io/csv.cpp
  ${PROJECT_SOURCE_DIR}/src/io/error.cpp
  ${PROJECT_SOURCE_DIR}/src/io/recording.cpp
  ${PROJECT_SOURCE_DIR}/src/io/recording_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/meta_yaml.cpp
  ${PROJECT_SOURCE_DIR}/src/io/tum.cpp
  ${PROJECT_SOURCE_DIR}/src/io/output.cpp
  ${PROJECT_SOURCE_DIR}/src/io/stream_line.cpp)
target_compile_features(rovar_fuzz_io PUBLIC cxx_std_17)
target_compile_options(rovar_fuzz_io PRIVATE ${ROVAR_FUZZ_COMPILE_OPTIONS})
target_include_directories(rovar_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(rovar_fuzz_io PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rovar_fuzz_io PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)

foreach(name fuzz_recording fuzz_meta_yaml fuzz_tum fuzz_stream_line)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${ROVAR_FUZZ_COMPILE_OPTIONS})
  target_link_options(${name} PRIVATE ${ROVAR_FUZZ_LINK_OPTIONS})
  target_link_libraries(${name} PRIVATE rovar_fuzz_io)
endforeach()
# The harness copies the sample recording from the source tree at start.
target_compile_definitions(fuzz_recording PRIVATE ROVAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
