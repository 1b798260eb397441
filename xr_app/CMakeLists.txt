# xr_app: the thinvol binary. main.cpp parses arguments and wires the modules;
# each subcommand lives in its own file under src/.
file(GLOB THINVOL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(thinvol_app STATIC ${THINVOL_APP_SOURCES})
target_include_directories(thinvol_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(thinvol_app PUBLIC thinvol_scene thinvol_interaction thinvol_renderer thinvol_bench CLI11::CLI11
                                  PRIVATE thinvol_warnings nlohmann_json::nlohmann_json
                                          PkgConfig::TOMLPP)
# The shipped settings are read from the source tree's config/ folder.
target_compile_definitions(thinvol_app PRIVATE THINVOL_VERSION="${PROJECT_VERSION}"
                                               THINVOL_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(thinvol main.cpp)
target_link_libraries(thinvol PRIVATE thinvol_app thinvol_warnings)
set_target_properties(thinvol PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
