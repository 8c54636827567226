# The factor graph (DESIGN.md "graph::WindowSmoother | graph::BatchSmoother"): the Ceres
# adapter and marginalisation, the node inputs from a recording, the smoothers, config.
target_sources(rovar_core PRIVATE
  acceleration_estimate.cpp
  mixture_em.cpp
  factor_graph.cpp
  graph_core.cpp
  graph_inputs.cpp
  online_inputs.cpp
  smoother.cpp
  graph_config.cpp
  factor_registry.cpp
)
