# Core: error and diagnostic types shared by every module (std only).
add_library(gbm_core INTERFACE)
target_include_directories(gbm_core INTERFACE ${PROJECT_SOURCE_DIR})

add_subdirectory(geometry)
add_subdirectory(model)
add_subdirectory(partition)
add_subdirectory(solver)
add_subdirectory(monitor)
add_subdirectory(protocols)
if(GBM_WITH_MPI)
  add_subdirectory(mpi)
endif()
