# The decomposition of a model over ranks: the grain graph, its partition by METIS (Debian's
# libmetis-dev; METIS is used here only) and the loads and halo of each rank (docs/scaling.md).
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
add_library(gbm_partition partition.cpp)
target_include_directories(gbm_partition PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gbm_partition PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(gbm_partition PUBLIC gbm_model PRIVATE ${METIS_LIBRARY})
