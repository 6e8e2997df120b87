# The structure-of-arrays stores of the mechanical model and building them from a zoned mesh.
add_library(gbm_model model.cpp)
target_include_directories(gbm_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_model PUBLIC gbm_core gbm_kernels gbm_geometry)
