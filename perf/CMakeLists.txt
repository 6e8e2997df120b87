# Benchmarks that print JSON with domain counters. Not part of the default ctest run.
add_executable(gbm-perf gbm_perf.cpp)
target_link_libraries(gbm-perf PRIVATE gbm_io gbm_geometry gbm_model gbm_partition gbm_solver gbm_protocols CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json)
target_include_directories(gbm-perf PRIVATE ${PROJECT_SOURCE_DIR})
# The pass counts perf/pass_counts.py measured (callgrind), which `gbm-perf cycle` places beside its
# timings; --counts names another file.
target_compile_definitions(gbm-perf PRIVATE GBM_PASS_COUNTS="${PROJECT_SOURCE_DIR}/perf/pass_counts.json")
# Under mpirun, `gbm-perf ranks` spreads one model over the ranks (docs/scaling.md).
if(GBM_WITH_MPI)
  target_link_libraries(gbm-perf PRIVATE gbm_mpi)
  target_compile_definitions(gbm-perf PRIVATE GBM_WITH_MPI)
endif()
