# Benchmarks print figures and ratios; they pass or fail nothing.  Run them with the scripts
# beside this file (bench/fem, bench/untangle, bench/table1, ...).
add_executable(fem_bench fem_bench.cpp)
target_link_libraries(fem_bench PRIVATE hexmag_fem hexmag_mesher)
add_executable(untangle_bench untangle_bench.cpp)
target_link_libraries(untangle_bench PRIVATE hexmag_mesher)
