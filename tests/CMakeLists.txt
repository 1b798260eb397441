include(GoogleTest)

# One GoogleTest binary per module.

# The scene module.
file(GLOB THINVOL_SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp)
add_executable(thinvol_scene_tests ${THINVOL_SCENE_TEST_SOURCES})
target_link_libraries(thinvol_scene_tests PRIVATE thinvol_scene thinvol_warnings GTest::gtest_main
                                                  nlohmann_json::nlohmann_json)
target_compile_definitions(thinvol_scene_tests PRIVATE
  THINVOL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  THINVOL_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus"
  THINVOL_EXPECTED_IMAGES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/expected_images")
gtest_discover_tests(thinvol_scene_tests DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "THINVOL_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output")

file(GLOB THINVOL_INTERACTION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/interaction/*.cpp)
if(THINVOL_INTERACTION_TEST_SOURCES)
  add_executable(thinvol_interaction_tests ${THINVOL_INTERACTION_TEST_SOURCES})
  target_link_libraries(thinvol_interaction_tests PRIVATE thinvol_interaction thinvol_warnings
                                                          GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(thinvol_interaction_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/scene
                                                           ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_compile_definitions(thinvol_interaction_tests PRIVATE THINVOL_BINARY="$<TARGET_FILE:thinvol>")
  add_dependencies(thinvol_interaction_tests thinvol)
  gtest_discover_tests(thinvol_interaction_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THINVOL_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output")
endif()

# The command line, exercised as a user runs it (exit codes, messages, files).
file(GLOB THINVOL_CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(THINVOL_CLI_TEST_SOURCES)
  add_executable(thinvol_cli_tests ${THINVOL_CLI_TEST_SOURCES})
  target_include_directories(thinvol_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/scene)
  target_link_libraries(thinvol_cli_tests PRIVATE thinvol_scene thinvol_warnings GTest::gtest_main
                                                  nlohmann_json::nlohmann_json)
  target_compile_definitions(thinvol_cli_tests PRIVATE THINVOL_BINARY="$<TARGET_FILE:thinvol>"
                                                    THINVOL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(thinvol_cli_tests thinvol)
  gtest_discover_tests(thinvol_cli_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THINVOL_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output")
endif()

# The sanitizer build (THINVOL_FUZZ, scripts/sanitize.sh) runs the suites
# above: scene, interaction and the command line.
if(NOT THINVOL_FUZZ)
# The GPU renderer against the CPU reference, with the validation layer on
# (THINVOL_VALIDATION=1): any validation message fails a test.
file(GLOB THINVOL_RENDERER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/renderer/*.cpp)
if(THINVOL_RENDERER_TEST_SOURCES)
  add_executable(thinvol_renderer_tests ${THINVOL_RENDERER_TEST_SOURCES})
  target_include_directories(thinvol_renderer_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/scene)
  target_link_libraries(thinvol_renderer_tests PRIVATE thinvol_renderer thinvol_scene thinvol_warnings
                                                       GTest::gtest_main)
  gtest_discover_tests(thinvol_renderer_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THINVOL_VALIDATION=1")
endif()

# The desktop window under Xvfb (started by the test), driven by xdotool,
# with the validation layer on.
file(GLOB THINVOL_DESKTOP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/desktop/*.cpp)
if(THINVOL_DESKTOP_TEST_SOURCES)
  add_executable(thinvol_desktop_tests ${THINVOL_DESKTOP_TEST_SOURCES})
  # The panel is tested in-process (PanelTest.cpp): the app library and ImGui.
  target_include_directories(thinvol_desktop_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli
                                                           ${PROJECT_SOURCE_DIR}/xr_app/src)
  target_link_libraries(thinvol_desktop_tests PRIVATE thinvol_app thinvol_scene thinvol_warnings
                                                      GTest::gtest_main nlohmann_json::nlohmann_json
                                                      PkgConfig::IMGUI)
  target_compile_definitions(thinvol_desktop_tests PRIVATE THINVOL_BINARY="$<TARGET_FILE:thinvol>"
                                                        THINVOL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(thinvol_desktop_tests thinvol)
  gtest_discover_tests(thinvol_desktop_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THINVOL_VALIDATION=1" RUN_SERIAL TRUE TIMEOUT 300)
endif()

# The XR app on the real Monado runtime (null compositor) with both
# validation layers on; its pure parts (eye cameras, placement, bindings).
# Each run of the remote driver has a port of its own (XrTestUtil.hpp
# remoteDriverPort), so checkouts side by side do not meet; the tests still
# run one at a time (RUN_SERIAL: each loads both cores for seconds).
file(GLOB THINVOL_XR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/xr/*.cpp)
if(THINVOL_XR_TEST_SOURCES)
  add_executable(thinvol_xr_tests ${THINVOL_XR_TEST_SOURCES})
  target_include_directories(thinvol_xr_tests PRIVATE ${PROJECT_SOURCE_DIR}/xr_app/src
                                                      ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_link_libraries(thinvol_xr_tests PRIVATE thinvol_app thinvol_warnings GTest::gtest_main
                                                 nlohmann_json::nlohmann_json)
  target_compile_definitions(thinvol_xr_tests PRIVATE
    THINVOL_BINARY="$<TARGET_FILE:thinvol>"
    THINVOL_MONADO_MANIFEST="${PROJECT_SOURCE_DIR}/.deps/monado-v25.0.0/build/openxr_monado-dev.json")
  add_dependencies(thinvol_xr_tests thinvol)
  gtest_discover_tests(thinvol_xr_tests DISCOVERY_TIMEOUT 60
    PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
endif()

# thinvol bench, run as a user runs it (--tiny), with the validation layer on.
file(GLOB THINVOL_BENCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(THINVOL_BENCH_TEST_SOURCES)
  add_executable(thinvol_bench_tests ${THINVOL_BENCH_TEST_SOURCES})
  target_include_directories(thinvol_bench_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_link_libraries(thinvol_bench_tests PRIVATE thinvol_warnings GTest::gtest_main
                                                    nlohmann_json::nlohmann_json)
  target_compile_definitions(thinvol_bench_tests PRIVATE THINVOL_BINARY="$<TARGET_FILE:thinvol>")
  add_dependencies(thinvol_bench_tests thinvol)
  gtest_discover_tests(thinvol_bench_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THINVOL_VALIDATION=1" TIMEOUT 300)
endif()
endif()
