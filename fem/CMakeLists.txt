# hexmag_fem: Q1 hex linear elasticity.  Depends on hexmag_types, Eigen, Spectra and CHOLMOD
# (SuiteSparse) only: a user can analyse any hex mesh without the mesher's CGAL stack.
add_library(hexmag_fem STATIC
  src/gauss.cpp src/material.cpp src/hex8.cpp src/assemble.cpp src/boundary.cpp
  src/spd_solver.cpp src/solve.cpp src/stress.cpp)
target_include_directories(hexmag_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hexmag_fem PUBLIC hexmag_types PRIVATE CHOLMOD::CHOLMOD Threads::Threads)
