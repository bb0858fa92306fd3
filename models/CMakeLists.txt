find_package(CGAL REQUIRED)
# The Utah teapot's patches, compiled in so that `homotex models teapot-volume` needs no data file.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/teapot.bpt HOMOTEX_TEAPOT_BPT)
configure_file(teapot_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/teapot_data.cpp @ONLY)
add_library(homotex_models volumes.cpp patterns.cpp teapot.cpp ${CMAKE_CURRENT_BINARY_DIR}/teapot_data.cpp)
target_link_libraries(homotex_models PUBLIC homotex_core PRIVATE homotex_extract TBB::tbb CGAL::CGAL homotex_warnings)
