add_library(homotex_extract mc_tables.cpp marching_cubes.cpp mesh_analysis.cpp components.cpp)
find_package(CGAL REQUIRED)
target_link_libraries(homotex_extract PUBLIC homotex_core PRIVATE TBB::tbb CGAL::CGAL homotex_warnings)
