add_library(homotex_export gltf_writer.cpp)
target_link_libraries(homotex_export PUBLIC homotex_core PRIVATE TinyGLTF::TinyGLTF homotex_warnings)
