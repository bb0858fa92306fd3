add_executable(bench_core bench_core.cpp)
target_compile_definitions(bench_core PRIVATE HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}")
target_link_libraries(bench_core PRIVATE homotex_core homotex_models TBB::tbb homotex_warnings)

add_executable(bench_extract bench_extract.cpp)
target_link_libraries(bench_extract PRIVATE homotex_core homotex_extract TBB::tbb homotex_warnings)

add_executable(bench_bake bench_bake.cpp)
target_compile_definitions(bench_bake PRIVATE HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}")
target_link_libraries(bench_bake PRIVATE homotex_core homotex_extract homotex_bake homotex_models TBB::tbb homotex_warnings)

add_executable(bench_atlas bench_atlas.cpp)
target_compile_definitions(bench_atlas PRIVATE HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}")
target_link_libraries(bench_atlas PRIVATE homotex_core homotex_extract homotex_bake homotex_models TBB::tbb homotex_warnings)

add_executable(bench_render bench_render.cpp)
target_compile_definitions(bench_render PRIVATE HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}")
target_link_libraries(bench_render PRIVATE homotex_core homotex_extract homotex_bake homotex_render homotex_models TBB::tbb homotex_warnings)

add_executable(bench_carve bench_carve.cpp)
target_compile_definitions(bench_carve PRIVATE HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}")
target_link_libraries(bench_carve PRIVATE homotex_core homotex_extract homotex_models TBB::tbb homotex_warnings)
