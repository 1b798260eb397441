cmake_minimum_required(VERSION 3.25)
# C is needed: ITK's config runs FindHDF5, which fails without it.
project(thinvol VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(THINVOL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(THINVOL_WERROR "Treat warnings in thinvol code as errors" ON)
option(THINVOL_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(THINVOL_FUZZ "Build scene, interaction and the libFuzzer targets of tests/fuzz with clang's ASan + UBSan, and with THINVOL_BUILD_TESTS also the app and the scene, interaction and CLI tests (scripts/fuzz.sh, scripts/sanitize.sh)" OFF)

if(THINVOL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our code only (never for third-party headers, which are SYSTEM).
add_library(thinvol_warnings INTERFACE)
# -Wno-restrict: GCC 12 false positives in libstdc++ string code (GCC bug 105329).
target_compile_options(thinvol_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
                                                  $<$<BOOL:${THINVOL_WERROR}>:-Werror>)

find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(nanoflann CONFIG REQUIRED)
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONRRD ITKIONIFTI ITKIOMeta ITKIOTIFF ITKIOGDCM)
find_package(ZLIB REQUIRED)
find_package(Eigen3 3.3 CONFIG REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# Chunked volume sources: Zarr codecs, HTTP(S), lazy TIFF reads.
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(CURL REQUIRED IMPORTED_TARGET libcurl)
pkg_check_modules(TIFF REQUIRED IMPORTED_TARGET libtiff-4)
find_package(Vulkan REQUIRED)

if(THINVOL_FUZZ)
  # libFuzzer's coverage, ASan and UBSan in scene, interaction and the
  # targets (scripts/fuzz.sh configures build/fuzz with these alone).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined
                      "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/ItkClangCompat.hpp")
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(scene)
  add_subdirectory(interaction)
  add_subdirectory(tests/fuzz)
  if(THINVOL_BUILD_TESTS)
    # The whole app too, so that the scene, interaction and CLI tests run
    # under the sanitizers (scripts/sanitize.sh).
    add_subdirectory(renderer)
    add_subdirectory(bench)
    add_subdirectory(xr_app)
    find_package(GTest CONFIG REQUIRED)
    enable_testing()
    add_subdirectory(tests)
    # The app and the CLI tests' own code at -O0: it compiles in half the
    # time, and its hot loops are in scene (-O1) and in the Vulkan driver.
    # The scene and interaction tests keep -O1: their brute-force checks
    # run in the test code.
    foreach(target thinvol_renderer thinvol_bench thinvol_app thinvol thinvol_cli_tests)
      target_compile_options(${target} PRIVATE -O0)
    endforeach()
  endif()
  return()
endif()

add_subdirectory(scene)
add_subdirectory(renderer)
add_subdirectory(interaction)
add_subdirectory(bench)
add_subdirectory(xr_app)

if(THINVOL_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
