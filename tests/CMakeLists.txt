find_package(GTest REQUIRED)
include(GoogleTest)

# mib_add_test(NAME SOURCES a.cc b.cc LIBS lib... LABELS unit|data|cli)
# One executable per module; asserts stay on in tests.
function(mib_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main mib_compile_options)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MIB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_compile_options(${name} PRIVATE -UNDEBUG)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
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
  mib_add_test(authoring_${stem} SOURCES ${source} LIBS mib_authoring LABELS unit)
endforeach()

file(GLOB MIB_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*_test.cc)
foreach(source ${MIB_EVAL_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  # The golden-number tests read the motion-capture data root; the others only fixtures.
  set(labels unit)
  if(stem MATCHES "golden")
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
  foreach(source ${MIB_TRAIN_TESTS})
    get_filename_component(stem ${source} NAME_WE)
    mib_add_test(train_${stem} SOURCES ${source} LIBS mib_train LABELS train)
    if(stem MATCHES "_internal_test$")
      # Tests of the private LibTorch code in src/train, with the same precompiled header.
      target_link_libraries(train_${stem} PRIVATE "${TORCH_LIBRARIES}")
      target_include_directories(train_${stem} PRIVATE ${PROJECT_SOURCE_DIR}/src/train)
      target_precompile_headers(train_${stem} PRIVATE ${PROJECT_SOURCE_DIR}/src/train/torch_pch.h)
    endif()
  endforeach()
endif()

# The HTML player in headless Chromium (tests/browser/run.sh: node, npm and Chromium; it skips with
# exit 77 when one is missing). It opens a page that `mib convert` writes.
add_test(NAME browser_player COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run.sh)
set_tests_properties(browser_player PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 180
                     ENVIRONMENT "MIB_BIN=$<TARGET_FILE:mib>")
