# Geometry: tessellation (CGAL regular triangulation), clipping, regularisation, zoning, interfaces,
# the Tessellation of imported cells (the .tess file format itself is io/neper_tess). The only
# target that includes CGAL.
add_library(gbm_geometry
  specimen.cpp
  tessellation.cpp
  estimate.cpp
  laguerre.cpp
  polyhedron.cpp
  morphology.cpp
  regularise.cpp
  zoning.cpp
  imported_cells.cpp
)
target_include_directories(gbm_geometry PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gbm_geometry PUBLIC gbm_core Eigen3::Eigen PRIVATE CGAL::CGAL Threads::Threads)
target_link_libraries(gbm_geometry PRIVATE fmt::fmt)
