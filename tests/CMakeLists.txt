include(GoogleTest)
# Folders the tests read: the shared reference material and the unpacked libcgal-demo data.
set(HEXMAG_TEST_DEFS
  HEXMAG_SHARED_DIR="${HEXMAG_SHARED_DIR}"
  HEXMAG_DATA_DIR="${HEXMAG_DATA_DIR}"
  HEXMAG_BINARY="$<TARGET_FILE:hexmag>")

# hexmag_test(NAME LABEL sources... LIBS libs...)
function(hexmag_test name label)
  cmake_parse_arguments(T "" "FILTER" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${HEXMAG_TEST_DEFS})
  if(T_FILTER)
    gtest_discover_tests(${name} TEST_FILTER ${T_FILTER} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

hexmag_test(test_hex_topology unit mesher/test_hex_topology.cpp LIBS hexmag_mesher)
hexmag_test(test_io unit mesher/test_io.cpp LIBS hexmag_mesher)
hexmag_test(test_io_fuzz unit mesher/test_io_fuzz.cpp LIBS hexmag_mesher)
hexmag_test(test_surface_check unit mesher/test_surface_check.cpp LIBS hexmag_mesher)
hexmag_test(test_quality unit mesher/test_quality.cpp LIBS hexmag_mesher)
hexmag_test(test_cli_quality case cli/test_cli_quality.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json)
add_dependencies(test_cli_quality hexmag)
hexmag_test(test_cli_fem case cli/test_cli_fem.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json)
add_dependencies(test_cli_fem hexmag)
hexmag_test(test_cli_segment case cli/test_cli_segment.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json)
add_dependencies(test_cli_segment hexmag)
hexmag_test(test_gauss_hex8 unit fem/test_gauss_hex8.cpp LIBS hexmag_fem)
hexmag_test(test_fem_reference unit fem/test_fem_reference.cpp LIBS hexmag_fem hexmag_mesher
            FILTER "-*Slow*")
# The same program's *Slow* tests (the 160x16x16 cantilever, 131k dofs) run with scripts/test --slow.
gtest_discover_tests(test_fem_reference TEST_FILTER "*Slow*" TEST_SUFFIX "_slow"
                     PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
hexmag_test(test_fem_convergence unit fem/test_fem_convergence.cpp LIBS hexmag_fem)
hexmag_test(test_segment unit mesher/test_segment.cpp LIBS hexmag_mesher)
hexmag_test(test_tetrahedralize unit mesher/test_tetrahedralize.cpp LIBS hexmag_mesher)
hexmag_test(test_roi_box unit mesher/test_roi_box.cpp LIBS hexmag_mesher)
hexmag_test(test_magnify unit mesher/test_magnify.cpp LIBS hexmag_mesher)
hexmag_test(test_tet_deform unit mesher/test_tet_deform.cpp LIBS hexmag_mesher)
hexmag_test(test_untangle unit mesher/test_untangle.cpp LIBS hexmag_mesher)
hexmag_test(test_optimize unit mesher/test_optimize.cpp LIBS hexmag_mesher)
hexmag_test(test_cli_magnify case cli/test_cli_magnify.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json)
add_dependencies(test_cli_magnify hexmag)
hexmag_test(test_map_back unit mesher/test_map_back.cpp LIBS hexmag_mesher)
hexmag_test(test_extract_grid unit mesher/test_extract_grid.cpp LIBS hexmag_mesher)
hexmag_test(test_pipeline unit mesher/test_pipeline.cpp LIBS hexmag_mesher)
hexmag_test(test_cli_mesh case cli/test_cli_mesh.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json
            FILTER "-*Slow*")
add_dependencies(test_cli_mesh hexmag)
# Its *Slow* tests (a public model through the polycube at 10,000 hexes, minutes) run with
# scripts/test --slow.
gtest_discover_tests(test_cli_mesh TEST_FILTER "*Slow*" TEST_SUFFIX "_slow"
                     PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
hexmag_test(test_estimator unit adapt/test_estimator.cpp LIBS hexmag_adapt)
hexmag_test(test_cli_adapt case cli/test_cli_adapt.cpp LIBS hexmag_mesher nlohmann_json::nlohmann_json)
add_dependencies(test_cli_adapt hexmag)
hexmag_test(test_polycube unit mesher/test_polycube.cpp LIBS hexmag_mesher)
hexmag_test(test_distance unit adapt/test_distance.cpp LIBS hexmag_adapt)
