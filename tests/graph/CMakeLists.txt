rovar_add_test(graph_factor_graph_test factor_graph_test.cpp)
# factor_graph_test exercises the internal Ceres adapter (src/graph/factor_graph.hpp).
target_include_directories(graph_factor_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
rovar_add_test(graph_smoother_test smoother_test.cpp)
rovar_add_test(graph_online_inputs_test online_inputs_test.cpp)
