# mib_core: motion math. Depends on Eigen only, so a game engine can embed it.
file(GLOB MIB_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cc)
add_library(mib_core STATIC ${MIB_CORE_SOURCES})
target_include_directories(mib_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(mib_core PUBLIC Eigen3::Eigen PRIVATE mib_compile_options)

# mib_runtime: the embeddable in-betweening runtime (model file, network, controller, C API).
# Depends on mib_core and Eigen only (and the thread library, for the crowd's threads).
file(GLOB MIB_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cc)
add_library(mib_runtime STATIC ${MIB_RUNTIME_SOURCES})
find_package(Threads REQUIRED)
target_link_libraries(mib_runtime PUBLIC mib_core Threads::Threads PRIVATE mib_compile_options)

# mib_offline: file formats (BVH, GLB, assimp import) and JSON profiles.
file(GLOB MIB_OFFLINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/offline/*.cc)
add_library(mib_offline STATIC ${MIB_OFFLINE_SOURCES})
target_link_libraries(mib_offline
  PUBLIC mib_core
  PRIVATE mib_compile_options nlohmann_json::nlohmann_json fmt::fmt TinyGLTF::TinyGLTF assimp::assimp)
# The HTML player's page, style and script and the three.js bundle, compiled in so that mib writes
# self-contained pages (src/offline/embedded_files.h).
include(${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake)
mib_embed_file(TARGET mib_offline INPUT ${PROJECT_SOURCE_DIR}/web/player/player.html
               FUNCTION player_html)
mib_embed_file(TARGET mib_offline INPUT ${PROJECT_SOURCE_DIR}/web/player/player.css
               FUNCTION player_css)
mib_embed_file(TARGET mib_offline INPUT ${PROJECT_SOURCE_DIR}/web/player/player.js
               FUNCTION player_js)
mib_embed_file(TARGET mib_offline INPUT ${PROJECT_SOURCE_DIR}/web/player/motion_view.js
               FUNCTION motion_view_js)
mib_embed_file(TARGET mib_offline INPUT ${PROJECT_SOURCE_DIR}/third_party/three/three.player.min.js
               FUNCTION three_js)

# mib_authoring: keyframe plans (keys files, the authoring tool's compositions) resolved against a
# model and in-betweened; the layer above the file formats and the runtime that `mib generate`
# and `mib serve` share.
file(GLOB MIB_AUTHORING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/authoring/*.cc)
add_library(mib_authoring STATIC ${MIB_AUTHORING_SOURCES})
target_link_libraries(mib_authoring
  PUBLIC mib_offline mib_runtime
  PRIVATE mib_compile_options fmt::fmt)

# mib_server: `mib serve`, the authoring tool in the browser: an HTTP server (cpp-httplib, found
# through pkg-config) with a JSON API over mib_authoring, and the page's files (web/authoring/)
# compiled in, so that the tool runs from any folder.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
file(GLOB MIB_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*.cc)
add_library(mib_server STATIC ${MIB_SERVER_SOURCES})
target_link_libraries(mib_server
  PUBLIC mib_authoring
  PRIVATE mib_compile_options PkgConfig::HTTPLIB nlohmann_json::nlohmann_json fmt::fmt
          Threads::Threads)
foreach(file index.html app.css api.js app.js clip_browser.js composition.js ground.js key_panel.js
             stage.js timeline.js)
  string(REGEX REPLACE "[.]" "_" function "authoring_${file}")
  mib_embed_file(TARGET mib_server INPUT ${PROJECT_SOURCE_DIR}/web/authoring/${file}
                 FUNCTION ${function})
endforeach()

# mib_eval: the evaluation harness (benchmark windows, metrics, baselines, protocols, reports).
file(GLOB MIB_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cc)
add_library(mib_eval STATIC ${MIB_EVAL_SOURCES})
target_link_libraries(mib_eval
  PUBLIC mib_offline mib_runtime
  PRIVATE mib_compile_options nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)

# mib_train: LibTorch training of the Periodic Autoencoder (learned phases) and of the in-betweening
# network (mixture of experts, `mib train`). Its public headers are
# free of torch; only a few sources include it (each costs ~26 s and 1.2 GB to compile), through a
# precompiled header so that the cost is paid once per build.
if(MIB_BUILD_TRAINING)
  file(GLOB MIB_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/train/*.cc)
  add_library(mib_train STATIC ${MIB_TRAIN_SOURCES})
  target_link_libraries(mib_train
    PUBLIC mib_offline mib_runtime
    PRIVATE mib_compile_options "${TORCH_LIBRARIES}" nlohmann_json::nlohmann_json fmt::fmt
            Threads::Threads)
  target_precompile_headers(mib_train PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/train/torch_pch.h)
  # The commit a model was trained from, recorded in its metadata (as of the last configure; empty
  # outside a git checkout).
  execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE MIB_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                  RESULT_VARIABLE git_result)
  if(NOT git_result EQUAL 0)
    set(MIB_GIT_COMMIT "")
  endif()
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/train/moe_trainer.cc APPEND PROPERTY
               COMPILE_DEFINITIONS MIB_GIT_COMMIT="${MIB_GIT_COMMIT}")
endif()
