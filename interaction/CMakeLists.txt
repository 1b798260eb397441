# interaction: brushes, tools, ROI selection, undo/redo and sessions (paper
# Sect. 4 and 5.2, spec §4). Depends on scene only: no GPU, no XR.
file(GLOB THINVOL_INTERACTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(thinvol_interaction STATIC ${THINVOL_INTERACTION_SOURCES})
target_include_directories(thinvol_interaction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(thinvol_interaction
  PUBLIC thinvol_scene
  PRIVATE thinvol_warnings nanoflann::nanoflann nlohmann_json::nlohmann_json)
