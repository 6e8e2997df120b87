# Benchmarks that print JSON with domain counters. Not part of the default ctest run.
add_executable(gbm-perf gbm_perf.cpp)
target_link_libraries(gbm-perf PRIVATE gbm_io gbm_geometry gbm_model gbm_solver gbm_protocols CLI11::CLI11 fmt::fmt)
target_include_directories(gbm-perf PRIVATE ${PROJECT_SOURCE_DIR})
