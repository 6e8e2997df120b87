# The mechanical cycle as a oneTBB flow graph (and a serial executor). The only target that uses TBB.
add_library(gbm_solver solver.cpp validate.cpp mass_scaling.cpp pass_views.cpp active_set.cpp
            distributed.cpp drives.cpp pressure.cpp energy.cpp solver_state.cpp step_graph.cpp contact_search.cpp corrosion.cpp creep.cpp)
target_include_directories(gbm_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_solver PUBLIC gbm_model gbm_kernels PRIVATE TBB::tbb)
