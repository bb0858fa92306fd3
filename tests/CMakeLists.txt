find_package(Catch2 2 REQUIRED)
# Node.js runs the Khronos glTF validator (scripts/validate-gltf.js). Optional for building the
# tests: without it the validator's checks are skipped with a warning, except where
# HOMOTEX_REQUIRE_VALIDATOR is set at run time (.ci/run sets it; scripts/setup installs Node.js).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  set(HOMOTEX_NODE_PATH "${NODE_EXECUTABLE}")
else()
  set(HOMOTEX_NODE_PATH "")
  message(STATUS "Node.js not found: the tests will skip the glTF validator")
endif()
include(Catch)

add_executable(homotex_tests
  test_main.cpp test_bspline.cpp test_frame_box.cpp test_homotopy.cpp test_pattern.cpp
  test_mapping.cpp test_volume_io.cpp test_dicom.cpp test_vdb.cpp test_cli.cpp test_util.cpp test_extract.cpp test_export.cpp test_bake.cpp test_render.cpp test_cavity.cpp test_bezier.cpp test_patches.cpp test_lanes.cpp test_image_io.cpp consistency.cpp)
target_link_libraries(homotex_tests PRIVATE homotex_core homotex_extract homotex_bake homotex_export homotex_render homotex_models TBB::tbb TinyGLTF::TinyGLTF Catch2::Catch2 nlohmann_json::nlohmann_json
                      nifti::nifti2 openvdb::openvdb PkgConfig::SPNG ZLIB::ZLIB ${CMAKE_DL_LIBS} homotex_warnings)
target_compile_definitions(homotex_tests PRIVATE
  HOMOTEX_EXE="$<TARGET_FILE:homotex>"
  HOMOTEX_CMAKE="${CMAKE_COMMAND}"
  HOMOTEX_BINARY_DIR="${PROJECT_BINARY_DIR}"
  HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}"
  HOMOTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HOMOTEX_NODE="${HOMOTEX_NODE_PATH}")
add_dependencies(homotex_tests homotex homotex_oiio homotex_dicom homotex_vdb)
catch_discover_tests(homotex_tests)
