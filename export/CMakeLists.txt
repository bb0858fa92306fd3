add_library(homotex_export gltf_writer.cpp gltf_reader.cpp)
target_link_libraries(homotex_export PUBLIC homotex_core PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json  TBB::tbb homotex_warnings)
