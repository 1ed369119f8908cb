find_package(GTest REQUIRED)
include(GoogleTest)

# mib_add_test(NAME SOURCES a.cc b.cc LIBS lib... LABELS unit|data|cli [PREFIX p.])
# One executable per module; asserts stay on in tests. PREFIX starts the CTest names of its tests
# (so that `ctest -R server` selects a module).
function(mib_add_test name)
  cmake_parse_arguments(ARG "" "PREFIX" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main mib_compile_options)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MIB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(${name} PRIVATE -UNDEBUG)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${ARG_PREFIX}"
                       PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

file(GLOB MIB_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cc)
foreach(source ${MIB_CORE_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  mib_add_test(core_${stem} SOURCES ${source} LIBS mib_core LABELS unit)
endforeach()

file(GLOB MIB_RUNTIME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*_test.cc)
foreach(source ${MIB_RUNTIME_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  # The runtime links no file-format library; tests that need BVH or JSON add mib_offline.
  mib_add_test(runtime_${stem} SOURCES ${source} LIBS mib_runtime mib_offline LABELS unit)
endforeach()

file(GLOB MIB_OFFLINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/offline/*_test.cc)
foreach(source ${MIB_OFFLINE_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  mib_add_test(offline_${stem} SOURCES ${source} LIBS mib_offline nlohmann_json::nlohmann_json
               LABELS unit)
endforeach()

file(GLOB MIB_AUTHORING_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/authoring/*_test.cc)
foreach(source ${MIB_AUTHORING_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  mib_add_test(authoring_${stem} SOURCES ${source} LIBS mib_authoring LABELS unit
               PREFIX authoring.)
endforeach()

# The authoring tool's server: its API without HTTP, and over HTTP on a free port (with httplib's
# client).
file(GLOB MIB_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*_test.cc)
foreach(source ${MIB_SERVER_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  mib_add_test(server_${stem} SOURCES ${source}
               LIBS mib_server nlohmann_json::nlohmann_json PkgConfig::HTTPLIB LABELS unit
               PREFIX server.)
endforeach()

file(GLOB MIB_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*_test.cc)
foreach(source ${MIB_EVAL_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  # The golden-number tests read the motion-capture data root; the others only fixtures.
  set(labels unit)
  if(stem MATCHES "golden|_data_test$")
    set(labels data)
  endif()
  mib_add_test(eval_${stem} SOURCES ${source} LIBS mib_eval nlohmann_json::nlohmann_json
               LABELS ${labels})
endforeach()

add_subdirectory(cli)

if(MIB_BUILD_TRAINING)
  # The Periodic Autoencoder tests train small networks for a few seconds; those on real clips
  # need the data root (they skip without it).
  file(GLOB MIB_TRAIN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/train/*_test.cc)
  set(internal_sources)
  foreach(source ${MIB_TRAIN_TESTS})
    get_filename_component(stem ${source} NAME_WE)
    if(stem MATCHES "_internal_test$")
      list(APPEND internal_sources ${source})
    else()
      mib_add_test(train_${stem} SOURCES ${source} LIBS mib_train LABELS train)
    endif()
  endforeach()
  # Tests of the private LibTorch code in src/train, with the same precompiled header. They share
  # one executable so that the header (half a minute of compiling) is built once, not per file.
  mib_add_test(train_internal_test SOURCES ${internal_sources} LIBS mib_train LABELS train)
  target_link_libraries(train_internal_test PRIVATE "${TORCH_LIBRARIES}")
  target_include_directories(train_internal_test PRIVATE ${PROJECT_SOURCE_DIR}/src/train)
  target_precompile_headers(train_internal_test PRIVATE
                            ${PROJECT_SOURCE_DIR}/src/train/torch_pch.h)
endif()

# The HTML player in headless Chromium (tests/browser/run.sh: node, npm and Chromium; it skips with
# exit 77 when one is missing). It opens a page that `mib convert` writes.
add_test(NAME browser_player COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run.sh player.test.mjs)
set_tests_properties(browser_player PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 180
                     ENVIRONMENT "MIB_BIN=$<TARGET_FILE:mib>")
# The authoring tool (`mib serve` on a free port, the shipped model and examples/) in the same
# headless Chromium. RESOURCE_LOCK: the two share tests/browser/node_modules, which run.sh
# installs on first use.
add_test(NAME browser_authoring
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run.sh authoring.test.mjs)
set_tests_properties(browser_authoring PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "MIB_BIN=$<TARGET_FILE:mib>")
set_tests_properties(browser_player browser_authoring PROPERTIES RESOURCE_LOCK mib_browser_npm)
