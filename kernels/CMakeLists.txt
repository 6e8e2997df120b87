# Header-only numerical kernels: pure functions over spans (Eigen and std only).
add_library(gbm_kernels INTERFACE)
target_include_directories(gbm_kernels INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_kernels INTERFACE Eigen3::Eigen)
