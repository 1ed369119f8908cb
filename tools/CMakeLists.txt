file(GLOB MIB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mib/*.cc)
add_executable(mib ${MIB_CLI_SOURCES})
target_link_libraries(mib PRIVATE mib_offline mib_compile_options CLI11::CLI11 fmt::fmt
                                  nlohmann_json::nlohmann_json)
