add_library(homotex_models volumes.cpp patterns.cpp)
target_link_libraries(homotex_models PUBLIC homotex_core PRIVATE homotex_warnings)
