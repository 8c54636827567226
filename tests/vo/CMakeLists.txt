rovar_add_test(vo_features_test vo_features_test.cpp)
rovar_add_test(vo_trajectory3d_test trajectory3d_test.cpp)
rovar_add_test(vo_import_test vo_import_test.cpp)
rovar_add_test(vo_drift_test drift_test.cpp)
rovar_add_test(vo_stereo_frontend_test stereo_frontend_test.cpp)
# vo_import_test also runs `rovar import-vo` and `rovar vo-drift` end to end.
target_compile_definitions(vo_import_test PRIVATE ROVAR_BINARY="$<TARGET_FILE:rovar>")
add_dependencies(vo_import_test rovar)
