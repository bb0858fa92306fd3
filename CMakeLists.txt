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
option(HOMOTEX_FUZZ "Build the readers' libFuzzer targets (clang; scripts/fuzz)" OFF)

# The hot loops (the field's 4x4x4 neighbourhood, the texels) are written for four doubles per
# register: build for x86-64-v3 (AVX2) where this machine runs it, else for the baseline (the same
# code, slower). The compiler fuses no multiply-adds (-ffp-contract=off; the field's evaluation asks
# for its own, core/bspline.cpp), so every x86-64-v3 machine with the same libraries computes the
# same bytes; sqrt without errno so it inlines.
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }" HOMOTEX_X86_64_V3)
unset(CMAKE_REQUIRED_FLAGS)
add_compile_options(-ffp-contract=off -fno-math-errno)
if(HOMOTEX_X86_64_V3)
  add_compile_options(-march=x86-64-v3)
endif()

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
# bindings, which libopenimageio-dev does not install; the libraries are found by hand. Only the
# module core/image_oiio.cpp links them (core/image_oiio.h says why).
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIBRARY OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIBRARY OpenImageIO_Util REQUIRED)
add_library(oiio::oiio UNKNOWN IMPORTED)
set_target_properties(oiio::oiio PROPERTIES IMPORTED_LOCATION "${OIIO_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${OIIO_INCLUDE_DIR}"
                      INTERFACE_LINK_LIBRARIES "${OIIO_UTIL_LIBRARY}")
# DICOM through GDCM, linked only by the module core/dicom_gdcm.cpp (core/dicom_module.h says why).
find_package(GDCM 3.0 REQUIRED)
# OpenVDB, linked only by the module core/vdb_openvdb.cpp (core/vdb_module.h says why). Found by
# hand: Debian's FindOpenVDB.cmake brings its own FindTBB, which the project's TBBConfig supersedes.
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
add_library(openvdb::openvdb UNKNOWN IMPORTED)
set_target_properties(openvdb::openvdb PROPERTIES IMPORTED_LOCATION "${OPENVDB_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${OPENVDB_INCLUDE_DIR}" INTERFACE_LINK_LIBRARIES TBB::tbb)
# PNG and JPEG, on every command's path: libspng and libjpeg-turbo's TurboJPEG (pkg-config files).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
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

# cmake --install BUILD --prefix PREFIX: the executable in PREFIX/bin, its modules in
# PREFIX/lib/homotex (where core/module.h looks, beside the executable's tree), the user's pages in
# PREFIX/share/doc/homotex.
install(TARGETS homotex RUNTIME DESTINATION bin)
install(TARGETS homotex_oiio homotex_dicom homotex_vdb LIBRARY DESTINATION lib/homotex)
install(FILES README.md DESTINATION share/doc/homotex)
install(DIRECTORY docs/ DESTINATION share/doc/homotex/docs)

if(HOMOTEX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(HOMOTEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
