# The C API example: plain C against mib/mib.h, linked with the C++ runtime. The tests run it
# (tests/cli/c_api.cmake).
add_executable(mib_c_example inbetween.c)
target_link_libraries(mib_c_example PRIVATE mib_runtime m)
target_compile_options(mib_c_example PRIVATE -Wall -Wextra -Wpedantic -Werror)
set_target_properties(mib_c_example PROPERTIES LINKER_LANGUAGE CXX)
