# hexmag_adapt: error estimation, sizing fields and the adaptive loop (mesher + fem).
add_library(hexmag_adapt INTERFACE)
target_include_directories(hexmag_adapt INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_adapt INTERFACE hexmag_mesher hexmag_fem)
