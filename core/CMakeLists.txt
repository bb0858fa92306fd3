add_library(homotex_core
  volume.cpp volume_io.cpp nifti_io.cpp nrrd_io.cpp metaimage_io.cpp dicom.cpp vdb.cpp module.cpp file_util.cpp units.cpp mesh_util.cpp
  bspline.cpp frame.cpp box.cpp surface_box.cpp homotopy.cpp
  camera.cpp image.cpp png.cpp jpeg.cpp pattern.cpp mapping.cpp mapping_lanes.cpp mapping_analysis.cpp smooth.cpp smooth_choice.cpp fill.cpp huge_pages.cpp memory.cpp value_blocks.cpp cavity.cpp bezier.cpp)
target_include_directories(homotex_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(homotex_core
  PUBLIC Eigen3::Eigen
  PRIVATE homotex_warnings TBB::tbb nifti::nifti2 teem::teem ZLIB::ZLIB PkgConfig::SPNG PkgConfig::TURBOJPEG ${CMAKE_DL_LIBS})

# The OpenImageIO module, loaded by core/image.cpp on demand from <bin>/../lib/homotex/.
add_library(homotex_oiio MODULE image_oiio.cpp)
target_include_directories(homotex_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(homotex_oiio PRIVATE oiio::oiio homotex_warnings)
set_target_properties(homotex_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/homotex
                      CXX_VISIBILITY_PRESET hidden)

# The DICOM module, loaded by core/dicom.cpp on demand from the same folder.
add_library(homotex_dicom MODULE dicom_gdcm.cpp)
target_include_directories(homotex_dicom PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(homotex_dicom PRIVATE gdcmMSFF Eigen3::Eigen homotex_warnings)
set_target_properties(homotex_dicom PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/homotex
                      CXX_VISIBILITY_PRESET hidden)

# The OpenVDB module, loaded by core/vdb.cpp on demand from the same folder.
add_library(homotex_vdb MODULE vdb_openvdb.cpp)
target_include_directories(homotex_vdb PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(homotex_vdb PRIVATE openvdb::openvdb homotex_warnings)
# (Default visibility: OpenVDB's header templates hidden in the module crash openvdb::initialize().)
set_target_properties(homotex_vdb PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/homotex)
