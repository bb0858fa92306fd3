find_package(CGAL REQUIRED)
add_library(homotex_bake pipeline.cpp bake.cpp atlas.cpp atlas_geometry.cpp atlas_conformal.cpp atlas_unfold.cpp atlas_pack.cpp chart_param.cpp atlas_quality.cpp texel_bake.cpp uv_mesh.cpp seam_solve.cpp)
target_link_libraries(homotex_bake PUBLIC homotex_core homotex_extract PRIVATE TBB::tbb CGAL::CGAL homotex_warnings)
