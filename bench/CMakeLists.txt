add_executable(bench_core bench_core.cpp)
target_compile_definitions(bench_core PRIVATE HOMOTEX_MRI_DIR="${HOMOTEX_MRI_DIR}")
target_link_libraries(bench_core PRIVATE homotex_core homotex_models TBB::tbb homotex_warnings)

add_executable(bench_extract bench_extract.cpp)
target_link_libraries(bench_extract PRIVATE homotex_core homotex_extract TBB::tbb homotex_warnings)
