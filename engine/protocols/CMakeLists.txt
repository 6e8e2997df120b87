# Laboratory tests as small functions over the solver and the monitor: UCS, Brazilian.
add_library(gbm_protocols protocol.cpp runner.cpp confinement.cpp ucs.cpp brazilian.cpp creep.cpp calibration.cpp
                          creep_calibration.cpp)
target_include_directories(gbm_protocols PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_protocols PUBLIC gbm_solver gbm_monitor PRIVATE fmt::fmt)
