# The render stage: the reference ray-caster, the mesh renderer, image comparison and the mesh probe
# (nearest point and texture colour) of the consistency checks.
find_package(CGAL REQUIRED)
add_library(homotex_render raycast.cpp rasterize.cpp compare.cpp mesh_probe.cpp)
target_link_libraries(homotex_render PUBLIC homotex_core homotex_export PRIVATE TBB::tbb CGAL::CGAL homotex_warnings)
