# rovar_learned: the libtorch models (FusionNet, BlackBoxNet), datasets, training and
# inference, behind the torch-free headers in include/rovar/learned/. Only this folder
# includes libtorch (PRIVATE). With ROVAR_WITH_TORCH=OFF the same target is built from
# the stubs, which report that the learned parts are not built in.
if(ROVAR_WITH_TORCH)
  add_library(rovar_learned STATIC runtime_common.cpp dataset.cpp fusion_options.cpp runtime_torch.cpp fusion_net.cpp)
  target_link_libraries(rovar_learned PRIVATE ${TORCH_LIBRARIES})
  target_include_directories(rovar_learned SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_compile_definitions(rovar_learned PUBLIC ROVAR_WITH_TORCH=1)
else()
  add_library(rovar_learned STATIC runtime_common.cpp dataset.cpp fusion_options.cpp runtime_stub.cpp fusion_stub.cpp)
  target_compile_definitions(rovar_learned PUBLIC ROVAR_WITH_TORCH=0)
endif()
add_library(rovar::learned ALIAS rovar_learned)
rovar_target_defaults(rovar_learned)
target_link_libraries(rovar_learned PUBLIC rovar_core)
