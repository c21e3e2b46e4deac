# Benchmarks print figures and ratios; they pass or fail nothing.  Run them with bench/run.
add_executable(fem_bench fem_bench.cpp)
target_link_libraries(fem_bench PRIVATE hexmag_fem hexmag_mesher)
