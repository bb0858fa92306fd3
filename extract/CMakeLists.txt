find_package(CGAL REQUIRED)
find_package(OpenMesh REQUIRED CONFIG)   # CONFIG: not CGAL's FindOpenMesh module
add_library(homotex_extract mc_tables.cpp marching_cubes.cpp fine_extract.cpp mesh_analysis.cpp components.cpp decimate.cpp mesh_io.cpp carve.cpp patch_joins.cpp tessellate.cpp)
target_link_libraries(homotex_extract PUBLIC homotex_core PRIVATE TBB::tbb CGAL::CGAL OpenMeshCore OpenMeshTools homotex_warnings)
