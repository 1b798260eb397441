# libFuzzer targets for every reader family (THINVOL_FUZZ=ON, clang). Run one
# with scripts/fuzz.sh TARGET SECONDS; seeds in corpus/<target>/,
# dictionaries beside the targets.
set(THINVOL_FUZZ_TARGETS fuzz_zarr_metadata fuzz_zarr_chunk fuzz_zarr_store fuzz_mapped_raw
                         fuzz_tiff_stack fuzz_volume_file fuzz_mesh_file fuzz_session fuzz_toml
                         fuzz_dicom_folder)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
foreach(target IN LISTS THINVOL_FUZZ_TARGETS)
  if(target STREQUAL fuzz_toml)
    # The app's two TOML readers, compiled alone (the app itself is not built here).
    add_executable(${target} ${target}.cpp ${PROJECT_SOURCE_DIR}/xr_app/src/Config.cpp
                             ${PROJECT_SOURCE_DIR}/xr_app/src/XrBindings.cpp)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/xr_app/src)
    target_compile_definitions(${target} PRIVATE THINVOL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
    target_link_libraries(${target} PRIVATE PkgConfig::TOMLPP)
  else()
    add_executable(${target} ${target}.cpp)
  endif()
  # The readers' private headers (ZarrMetadata.hpp, SourceFactories.hpp).
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/scene/src)
  target_link_libraries(${target} PRIVATE thinvol_scene thinvol_interaction thinvol_warnings
                                          nlohmann_json::nlohmann_json)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The seeds of fuzz_dicom_folder, written through thinvol's own DICOM writer.
add_executable(write_dicom_seeds write_dicom_seeds.cpp)
target_link_libraries(write_dicom_seeds PRIVATE thinvol_scene thinvol_warnings)
