# tests/io: recording and trajectory I/O, meta.yaml, the inspect summary, fuzzing.
rovar_add_test(io_csv_test csv_test.cpp)
# csv_test exercises the internal tokenizer (src/io/csv.hpp).
target_include_directories(io_csv_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
rovar_add_test(io_recording_test recording_io_test.cpp)
rovar_add_test(io_meta_yaml_test meta_yaml_test.cpp)
rovar_add_test(io_tum_test tum_test.cpp)
rovar_add_test(io_inspect_test inspect_test.cpp)
rovar_add_test(io_validate_test validate_test.cpp)
rovar_add_test(io_fuzz_test fuzz_test.cpp)
rovar_add_test(io_importers_test importers_test.cpp)
# importers_test also checks the internal exact parsers (src/io/import_common.hpp).
target_include_directories(io_importers_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
rovar_add_test(io_table_test table_test.cpp)
target_include_directories(io_table_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
rovar_add_test(io_importers_real_test importers_real_test.cpp)
