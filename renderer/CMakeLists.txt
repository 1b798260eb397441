# renderer: the Vulkan renderer (thin and classical passes, later stereo
# and the window/XR targets). Depends on scene only; no OpenXR, GLFW or ImGui
# header here: the XR app and the window hand it images and creation hooks.
include(${PROJECT_SOURCE_DIR}/cmake/Shaders.cmake)

file(GLOB THINVOL_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(thinvol_renderer STATIC ${THINVOL_RENDERER_SOURCES})
target_include_directories(thinvol_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(thinvol_renderer PUBLIC thinvol_scene Vulkan::Vulkan
                                       PRIVATE thinvol_warnings)
# The Vulkan idiom `VkFooCreateInfo info{VK_STRUCTURE_TYPE_FOO_CREATE_INFO};`
# zero-initialises every other member on purpose.
target_compile_options(thinvol_renderer PRIVATE -Wno-missing-field-initializers)

set(THINVOL_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
thinvol_add_shaders(thinvol_renderer
  SOURCES ${THINVOL_SHADER_DIR}/thin.vert ${THINVOL_SHADER_DIR}/thin.frag
          ${THINVOL_SHADER_DIR}/classical.vert ${THINVOL_SHADER_DIR}/classical.frag
          ${THINVOL_SHADER_DIR}/classical_surface.vert ${THINVOL_SHADER_DIR}/classical_surface.geom
          ${THINVOL_SHADER_DIR}/classical_surface.frag ${THINVOL_SHADER_DIR}/present.vert
          ${THINVOL_SHADER_DIR}/present.frag ${THINVOL_SHADER_DIR}/composite.vert
          ${THINVOL_SHADER_DIR}/composite.frag
  DEPENDS ${THINVOL_SHADER_DIR}/thin_common.glsl ${THINVOL_SHADER_DIR}/volume_sampling.glsl
          ${THINVOL_SHADER_DIR}/paged_sampling.glsl
          ${THINVOL_SHADER_DIR}/classical_common.glsl
          ${THINVOL_SHADER_DIR}/march.glsl ${THINVOL_SHADER_DIR}/march_params.glsl
          ${THINVOL_SHADER_DIR}/skipping.glsl ${THINVOL_SHADER_DIR}/preintegration.glsl
          ${THINVOL_SHADER_DIR}/views.glsl ${THINVOL_SHADER_DIR}/frames.glsl)
