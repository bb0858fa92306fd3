add_library(homotex_core
  volume.cpp volume_io.cpp nifti_io.cpp nrrd_io.cpp file_util.cpp
  bspline.cpp frame.cpp box.cpp surface_box.cpp homotopy.cpp
  camera.cpp image.cpp pattern.cpp mapping.cpp mapping_lanes.cpp mapping_analysis.cpp smooth.cpp smooth_choice.cpp fill.cpp huge_pages.cpp value_blocks.cpp cavity.cpp bezier.cpp)
target_include_directories(homotex_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(homotex_core
  PUBLIC Eigen3::Eigen
  PRIVATE homotex_warnings TBB::tbb nifti::nifti2 teem::teem oiio::oiio)
