rovar_add_test(apps_cli_test cli_test.cpp)
target_compile_definitions(apps_cli_test PRIVATE ROVAR_BINARY="$<TARGET_FILE:rovar>")
add_dependencies(apps_cli_test rovar)
