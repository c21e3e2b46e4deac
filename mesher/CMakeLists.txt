# hexmag_types: the mesh types and the Eigen-only helpers every module may use (fem included).
add_library(hexmag_types STATIC src/hex_topology.cpp)
target_include_directories(hexmag_types PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_types PUBLIC Eigen3::Eigen)

# CGAL, OpenMesh and TetGen headers appear only in src/adapters/*.cpp.
add_library(hexmag_adapters STATIC
  src/adapters/openmesh_read.cpp
  src/adapters/cgal_self_intersect.cpp
  src/adapters/cgal_skeleton.cpp
  src/adapters/deterministic_heap.cpp
  src/adapters/cgal_sdf.cpp
  src/adapters/cgal_graphcut.cpp
  src/adapters/tetgen_tetrahedralize.cpp
  src/adapters/cgal_arap.cpp)
target_include_directories(hexmag_adapters PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_adapters PRIVATE hexmag_types OpenMeshCore CGAL::CGAL TetGen::TetGen)

add_library(hexmag_mesher STATIC
  src/text_io.cpp
  src/io_hex.cpp
  src/io_surface.cpp
  src/io_ply.cpp
  src/surface_check.cpp
  src/aabb.cpp
  src/quality.cpp
  src/shapes.cpp
  src/segment.cpp
  src/tet_volumes.cpp
  src/tetrahedralize.cpp
  src/roi_box.cpp
  src/magnify.cpp
  src/magnify_volume.cpp
  src/tet_deform.cpp
  src/untangle.cpp
  src/map_back.cpp
  src/extract_grid.cpp
  src/optimize.cpp src/pipeline.cpp src/features.cpp src/polycube.cpp src/polycube_deform.cpp src/extract_polycube.cpp)
target_include_directories(hexmag_mesher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_mesher PUBLIC hexmag_types PRIVATE hexmag_adapters TBB::tbb)
# Boost's graph-cut code trips GCC 12's -Wmaybe-uninitialized inside Boost itself.
set_source_files_properties(src/adapters/cgal_graphcut.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
