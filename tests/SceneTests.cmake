# The scene tests: included by tests/CMakeLists.txt and by the sanitizer
# build (THINVOL_FUZZ with THINVOL_BUILD_TESTS, scripts/sanitize.sh).
set(THINVOL_TESTS_DIR ${PROJECT_SOURCE_DIR}/tests)
file(GLOB THINVOL_SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${THINVOL_TESTS_DIR}/scene/*.cpp)
add_executable(thinvol_scene_tests ${THINVOL_SCENE_TEST_SOURCES})
target_link_libraries(thinvol_scene_tests PRIVATE thinvol_scene thinvol_warnings GTest::gtest_main
                                                  nlohmann_json::nlohmann_json)
target_compile_definitions(thinvol_scene_tests PRIVATE
  THINVOL_TEST_DATA_DIR="${THINVOL_TESTS_DIR}/data"
  THINVOL_FUZZ_CORPUS_DIR="${THINVOL_TESTS_DIR}/fuzz/corpus"
  THINVOL_EXPECTED_IMAGES_DIR="${THINVOL_TESTS_DIR}/expected_images")
gtest_discover_tests(thinvol_scene_tests DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "THINVOL_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-output")
