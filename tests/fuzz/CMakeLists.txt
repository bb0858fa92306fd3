# libFuzzer targets for the readers (HOMOTEX_FUZZ=ON, compiled by clang with
# -fsanitize=fuzzer-no-link and the sanitizers everywhere: scripts/fuzz configures it).
foreach(target nifti nifti_gz nrrd metaimage raw bpt image gltf)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE homotex_core homotex_export homotex_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
