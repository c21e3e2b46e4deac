# hexmag_fem: Q1 hex linear elasticity.  Depends on hexmag_types, Eigen and Spectra only.
add_library(hexmag_fem INTERFACE)
target_include_directories(hexmag_fem INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_fem INTERFACE hexmag_types)
