# Materials and (later) the structure-of-arrays stores of the mechanical model.
add_library(gbm_model INTERFACE)
target_include_directories(gbm_model INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_model INTERFACE gbm_core gbm_kernels)
