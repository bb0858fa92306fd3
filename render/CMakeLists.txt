# The render stage: the reference ray-caster, the mesh renderer and image comparison.
add_library(homotex_render raycast.cpp rasterize.cpp compare.cpp)
target_link_libraries(homotex_render PUBLIC homotex_core homotex_export PRIVATE TBB::tbb homotex_warnings)
