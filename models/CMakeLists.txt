# generators: see models/CMakeLists.txt
