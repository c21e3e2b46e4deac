add_executable(hexmag main.cpp args.cpp report.cpp fem_setup.cpp cmd_info.cpp cmd_quality.cpp cmd_modal.cpp cmd_solve.cpp cmd_segment.cpp cmd_magnify.cpp cmd_mesh.cpp cmd_shape.cpp cmd_adapt.cpp cmd_compare.cpp adapt_case.cpp pipeline_options.cpp cmd_polycube.cpp)
target_link_libraries(hexmag PRIVATE hexmag_mesher hexmag_fem hexmag_adapt nlohmann_json::nlohmann_json)
