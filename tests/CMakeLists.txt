include(GoogleTest)
# Folders the tests read: the shared reference material and the unpacked libcgal-demo data.
set(HEXMAG_TEST_DEFS
  HEXMAG_SHARED_DIR="${HEXMAG_SHARED_DIR}"
  HEXMAG_DATA_DIR="${HEXMAG_DATA_DIR}"
  HEXMAG_BINARY="$<TARGET_FILE:hexmag>")

# hexmag_test(NAME LABEL sources... LIBS libs...)
function(hexmag_test name label)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${HEXMAG_TEST_DEFS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

hexmag_test(test_hex_topology unit mesher/test_hex_topology.cpp LIBS hexmag_types)
hexmag_test(test_io unit mesher/test_io.cpp LIBS hexmag_mesher)
hexmag_test(test_io_fuzz unit mesher/test_io_fuzz.cpp LIBS hexmag_mesher)
hexmag_test(test_surface_check unit mesher/test_surface_check.cpp LIBS hexmag_mesher)
hexmag_test(test_quality unit mesher/test_quality.cpp LIBS hexmag_mesher)
hexmag_test(test_cli_quality case cli/test_cli_quality.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json)
add_dependencies(test_cli_quality hexmag)
hexmag_test(test_gauss_hex8 unit fem/test_gauss_hex8.cpp LIBS hexmag_fem)
hexmag_test(test_fem_reference unit fem/test_fem_reference.cpp LIBS hexmag_fem hexmag_mesher)
hexmag_test(test_fem_convergence unit fem/test_fem_convergence.cpp LIBS hexmag_fem)
