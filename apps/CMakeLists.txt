# The gbm command line.
add_executable(gbm main.cpp tessellate_command.cpp run_command.cpp calibrate_command.cpp
                   calibrate_creep_command.cpp study_command.cpp)
# gbm study draws its figure with this script (when /usr/bin/python3 is there).
target_compile_definitions(gbm PRIVATE GBM_PLOT_STUDY="${PROJECT_SOURCE_DIR}/apps/plot_study.py")
target_include_directories(gbm PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm PRIVATE gbm_io gbm_geometry gbm_protocols CLI11::CLI11 fmt::fmt)
# The build it ran with, recorded in output files: the git description of the source tree, taken
# at every build (not only at configure time), in build_id.hpp.
add_custom_target(gbm_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_id.hpp
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_id.hpp
  COMMENT "Recording the build's git description")
add_dependencies(gbm gbm_build_id)
target_include_directories(gbm PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
