# tests/eval
rovar_add_test(eval_metrics_test metrics_test.cpp)
rovar_add_test(eval_report_test report_test.cpp)
