# The factor graph (DESIGN.md "graph::WindowSmoother | graph::BatchSmoother"): the Ceres
# adapter and marginalisation, the node inputs from a recording, the smoothers, config.
# The longest compiles first (the top-level CMakeLists.txt says why).
target_sources(rovar_core PRIVATE
  factor_registry.cpp
  factor_graph.cpp
  acceleration_estimate.cpp
  mixture_em.cpp
  graph_core.cpp
  graph_inputs.cpp
  online_inputs.cpp
  smoother.cpp
  graph_config.cpp
)
