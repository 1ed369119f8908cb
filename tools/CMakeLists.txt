file(GLOB MIB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mib/*.cc)
if(NOT MIB_BUILD_TRAINING)
  # The learned-phase commands need LibTorch.
  list(FILTER MIB_CLI_SOURCES EXCLUDE REGEX "/(command_train_phases|command_phases|phase_inputs|command_train|command_train_delta|command_bench_train|openmp_env|training_run)\\.cc$")
endif()
add_executable(mib ${MIB_CLI_SOURCES})
target_link_libraries(mib PRIVATE mib_runtime mib_offline mib_authoring mib_server mib_eval mib_compile_options CLI11::CLI11 fmt::fmt
                                  nlohmann_json::nlohmann_json)
if(MIB_BUILD_TRAINING)
  target_link_libraries(mib PRIVATE mib_train)
  target_compile_definitions(mib PRIVATE MIB_HAVE_TRAINING)
  # bench-train finds bench/train_moe.py in the source tree by default.
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/mib/command_bench_train.cc APPEND PROPERTY
               COMPILE_DEFINITIONS MIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
