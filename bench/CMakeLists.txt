find_package(benchmark REQUIRED)

# rovar_add_bench(NAME SOURCE...) : one Google Benchmark program.
function(rovar_add_bench name)
  add_executable(${name} ${ARGN})
  rovar_target_defaults(${name})
  target_compile_definitions(${name} PRIVATE ROVAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE rovar_trackers benchmark::benchmark_main)
endfunction()

rovar_add_bench(bench_foundation foundation_bench.cpp)
rovar_add_bench(bench_rf rf_bench.cpp)
rovar_add_bench(bench_vo vo_bench.cpp)
target_include_directories(bench_vo PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # vo/synthetic_stereo.hpp
rovar_add_bench(bench_graph graph_bench.cpp)
rovar_add_bench(bench_learned learned_bench.cpp)
rovar_add_bench(bench_stream_soak stream_soak_bench.cpp)
