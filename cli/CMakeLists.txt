add_executable(homotex main.cpp volume_input.cpp cmd_info.cpp cmd_models.cpp cmd_pattern.cpp cmd_probe.cpp cmd_extract.cpp cmd_bake.cpp cmd_raycast.cpp cmd_render.cpp cmd_compare.cpp view_args.cpp cavity_args.cpp)
target_compile_definitions(homotex PRIVATE HOMOTEX_VERSION="${PROJECT_VERSION}")
target_link_libraries(homotex PRIVATE homotex_core homotex_extract homotex_bake homotex_export homotex_render homotex_models TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json homotex_warnings)
add_dependencies(homotex homotex_oiio homotex_dicom homotex_vdb)   # loaded on demand (core/image_oiio.h)
