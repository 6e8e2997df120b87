# The measurement system: gauges, stress region, crack catalogue, derived properties. Model only.
add_library(gbm_monitor gauges.cpp cracks.cpp derived.cpp localisation.cpp)
target_include_directories(gbm_monitor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_monitor PUBLIC gbm_model)
