# The solver's Communicator over MPI (Debian's Open MPI: libopenmpi-dev). MPI is used here only,
# and only when the build has GBM_MPI (docs/scaling.md).
add_library(gbm_mpi mpi_communicator.cpp)
target_include_directories(gbm_mpi PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_mpi PUBLIC gbm_solver PRIVATE MPI::MPI_CXX)
