# mib_core: motion math. Depends on Eigen only, so a game engine can embed it.
file(GLOB MIB_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cc)
add_library(mib_core STATIC ${MIB_CORE_SOURCES})
target_include_directories(mib_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(mib_core PUBLIC Eigen3::Eigen PRIVATE mib_compile_options)

# mib_offline: file formats (BVH, GLB, assimp import) and JSON profiles.
file(GLOB MIB_OFFLINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/offline/*.cc)
add_library(mib_offline STATIC ${MIB_OFFLINE_SOURCES})
target_link_libraries(mib_offline
  PUBLIC mib_core
  PRIVATE mib_compile_options nlohmann_json::nlohmann_json fmt::fmt TinyGLTF::TinyGLTF assimp::assimp)
