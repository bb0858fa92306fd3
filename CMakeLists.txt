cmake_minimum_required(VERSION 3.22)
project(homotex VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HOMOTEX_BUILD_TESTS "Build the Catch2 test suite" ON)

# Warnings live in one INTERFACE target that every project target links privately.
add_library(homotex_warnings INTERFACE)
target_compile_options(homotex_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
# Debian 12's NIFTIConfig.cmake names files that are not installed, so nifticlib is found by hand.
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
add_library(nifti::nifti2 UNKNOWN IMPORTED)
set_target_properties(nifti::nifti2 PROPERTIES IMPORTED_LOCATION "${NIFTI2_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${NIFTI_INCLUDE_DIR}"
                      INTERFACE_LINK_LIBRARIES "${ZNZ_LIBRARY};ZLIB::ZLIB;m")
# Debian 12's OpenImageIOConfig.cmake (through Imath's) names the command-line tools and Python
# bindings, which libopenimageio-dev does not install; the libraries are found by hand.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIBRARY OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIBRARY OpenImageIO_Util REQUIRED)
add_library(oiio::oiio UNKNOWN IMPORTED)
set_target_properties(oiio::oiio PROPERTIES IMPORTED_LOCATION "${OIIO_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${OIIO_INCLUDE_DIR}"
                      INTERFACE_LINK_LIBRARIES "${OIIO_UTIL_LIBRARY}")
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_path(TEEM_INCLUDE_DIR teem/nrrd.h REQUIRED)
find_library(TEEM_LIBRARY teem REQUIRED)
add_library(teem::teem UNKNOWN IMPORTED)
set_target_properties(teem::teem PROPERTIES IMPORTED_LOCATION "${TEEM_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${TEEM_INCLUDE_DIR}")

set(HOMOTEX_MRI_DIR "/usr/share/mricron/templates" CACHE PATH "Where mricron-data puts ch2.nii.gz")

add_subdirectory(core)
add_subdirectory(extract)
add_subdirectory(bake)
add_subdirectory(export)
add_subdirectory(render)
add_subdirectory(models)
add_subdirectory(cli)
add_subdirectory(bench)

if(HOMOTEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
