# Input and output: scene parsing and validation with units, the Neper .tess format, HDF5/XDMF
# writers.
add_library(gbm_io
  units.cpp
  scene.cpp
  scene_reader.cpp
  scene_specimen.cpp
  scene_material.cpp
  scene_minerals.cpp
  scene_solver.cpp
  scene_protocol.cpp
  scene_corrosion.cpp
  scene_edit.cpp
  default_scene.cpp
  neper_tess.cpp
  geometry_writer.cpp
  results.cpp
  checkpoint.cpp
  json.cpp
)
target_include_directories(gbm_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gbm_io PUBLIC gbm_core gbm_geometry gbm_model nlohmann_json::nlohmann_json
                      PRIVATE tomlplusplus::tomlplusplus fmt::fmt HDF5::HDF5)
