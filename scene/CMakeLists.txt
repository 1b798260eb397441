# scene: data, I/O, geometry, frames, phantoms and the CPU reference renderer.
# Plain C++: no Vulkan, no OpenXR, no windowing.
file(GLOB THINVOL_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(thinvol_scene STATIC ${THINVOL_SCENE_SOURCES})
target_include_directories(thinvol_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(thinvol_scene PUBLIC GLM_ENABLE_EXPERIMENTAL)
target_link_libraries(thinvol_scene
  PUBLIC glm::glm Threads::Threads
  PRIVATE thinvol_warnings OpenMeshCore nlohmann_json::nlohmann_json PkgConfig::STB ZLIB::ZLIB Eigen3::Eigen
          PkgConfig::BLOSC PkgConfig::ZSTD PkgConfig::CURL PkgConfig::TIFF
          ${ITK_LIBRARIES} ${CMAKE_DL_LIBS})
# ITK's headers only where ITK is used (VolumeIO*.cpp), as SYSTEM to keep our warnings clean.
target_include_directories(thinvol_scene SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
