# libFuzzer targets for the chunked volume readers (THINVOL_FUZZ=ON, clang).
# Run one with scripts/fuzz.sh TARGET SECONDS; seeds in corpus/<target>/,
# dictionaries beside the targets.
set(THINVOL_FUZZ_TARGETS fuzz_zarr_metadata fuzz_zarr_chunk fuzz_zarr_store fuzz_mapped_raw
                         fuzz_tiff_stack)
foreach(target IN LISTS THINVOL_FUZZ_TARGETS)
  add_executable(${target} ${target}.cpp)
  # The readers' private headers (ZarrMetadata.hpp, SourceFactories.hpp).
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/scene/src)
  target_link_libraries(${target} PRIVATE thinvol_scene thinvol_warnings nlohmann_json::nlohmann_json)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
