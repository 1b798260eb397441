# xr_app: the thinvol binary. main.cpp parses arguments and wires the modules;
# each subcommand lives in its own file under src/.
# Dear ImGui: Debian's libimgui.a, which already holds the GLFW and Vulkan
# backends (nothing of ImGui is compiled here); GLFW for the desktop window.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET GLOBAL imgui)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

# The OpenXR loader and headers (Debian: libopenxr-dev, 1.0.20).
pkg_check_modules(OPENXR REQUIRED IMPORTED_TARGET openxr)
file(GLOB THINVOL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(thinvol_app STATIC ${THINVOL_APP_SOURCES})
target_include_directories(thinvol_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(thinvol_app PUBLIC thinvol_scene thinvol_interaction thinvol_renderer thinvol_bench CLI11::CLI11
                                  PRIVATE thinvol_warnings nlohmann_json::nlohmann_json
                                          PkgConfig::TOMLPP PkgConfig::IMGUI PkgConfig::GLFW
                                          PkgConfig::OPENXR)
# The shipped settings are read from the source tree's config/ folder.
target_compile_definitions(thinvol_app PRIVATE THINVOL_VERSION="${PROJECT_VERSION}"
                                               THINVOL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(thinvol main.cpp)
target_link_libraries(thinvol PRIVATE thinvol_app thinvol_warnings)
if(THINVOL_FUZZ OR THINVOL_SANITIZE)
  # The libraries' dlclose calls bind to this one (SanitizerNoDlclose.cpp).
  target_sources(thinvol PRIVATE SanitizerNoDlclose.cpp)
  target_link_options(thinvol PRIVATE -Wl,--export-dynamic-symbol=dlclose)
endif()
set_target_properties(thinvol PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The Vulkan and OpenXR idiom `VkFooCreateInfo info{VK_STRUCTURE_TYPE_FOO_CREATE_INFO};`
# / `XrFoo x{XR_TYPE_FOO};` (the window's swapchain code, the XR app)
# zero-initialises every other member on purpose; GCC's -Wextra calls that a
# missing initializer.
target_compile_options(thinvol_app PRIVATE -Wno-missing-field-initializers)
