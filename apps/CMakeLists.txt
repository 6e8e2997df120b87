# The gbm command line.
add_executable(gbm main.cpp tessellate_command.cpp run_command.cpp calibrate_command.cpp)
target_include_directories(gbm PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm PRIVATE gbm_io gbm_geometry gbm_protocols CLI11::CLI11 fmt::fmt)
target_compile_definitions(gbm PRIVATE GBM_BUILD="${PROJECT_VERSION}-${GBM_GIT_DESCRIBE}")
