include(GoogleTest)

# One GoogleTest binary per module.
file(GLOB THINVOL_SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp)
add_executable(thinvol_scene_tests ${THINVOL_SCENE_TEST_SOURCES})
target_link_libraries(thinvol_scene_tests PRIVATE thinvol_scene thinvol_warnings GTest::gtest_main
                                                  nlohmann_json::nlohmann_json)
target_compile_definitions(thinvol_scene_tests PRIVATE
  THINVOL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  THINVOL_EXPECTED_IMAGES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/expected_images")
gtest_discover_tests(thinvol_scene_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "THINVOL_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output")

# The command line, exercised as a user runs it (exit codes, messages, files).
file(GLOB THINVOL_CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(THINVOL_CLI_TEST_SOURCES)
  add_executable(thinvol_cli_tests ${THINVOL_CLI_TEST_SOURCES})
  target_link_libraries(thinvol_cli_tests PRIVATE thinvol_scene thinvol_warnings GTest::gtest_main
                                                  nlohmann_json::nlohmann_json)
  target_compile_definitions(thinvol_cli_tests PRIVATE THINVOL_BINARY="$<TARGET_FILE:thinvol>"
                                                    THINVOL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(thinvol_cli_tests thinvol)
  gtest_discover_tests(thinvol_cli_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "THINVOL_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output")
endif()
