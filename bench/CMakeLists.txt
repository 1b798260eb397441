# bench: `thinvol bench` (issue 6): run time against error, the speed ratios,
# the numerical-stability stress test and scaling. Links the modules it
# measures; nothing below it depends on it.
include(${PROJECT_SOURCE_DIR}/cmake/Shaders.cmake)

file(GLOB THINVOL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(thinvol_bench STATIC ${THINVOL_BENCH_SOURCES})
target_include_directories(thinvol_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(thinvol_bench
  PUBLIC thinvol_scene thinvol_renderer thinvol_interaction nlohmann_json::nlohmann_json
  PRIVATE thinvol_warnings)
target_compile_options(thinvol_bench PRIVATE -Wno-missing-field-initializers)

# The frame probe evaluates the thin pass's own frame code (frames.glsl) in a
# compute shader, so that the stress test measures the GPU's float32 frames.
set(THINVOL_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
thinvol_add_shaders(thinvol_bench
  SOURCES ${THINVOL_SHADER_DIR}/frame_probe.comp
  DEPENDS ${THINVOL_SHADER_DIR}/frames.glsl)
