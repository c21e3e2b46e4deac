# hexmag_adapt: error estimation, sizing fields and the adaptive loop (mesher + fem).
add_library(hexmag_adapt STATIC src/estimator.cpp src/sizing.cpp src/distance.cpp)
target_include_directories(hexmag_adapt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_adapt PUBLIC hexmag_mesher hexmag_fem)
