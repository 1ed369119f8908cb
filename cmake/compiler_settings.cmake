# Project-wide compiler settings: warnings are errors, sanitizers on request, no host probing.
add_library(mib_compile_options INTERFACE)
target_compile_options(mib_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
if(MIB_NATIVE)
  target_compile_options(mib_compile_options INTERFACE -march=native)
endif()
if(MIB_SANITIZE)
  set(MIB_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  add_compile_options(${MIB_SANITIZER_FLAGS})
  add_link_options(${MIB_SANITIZER_FLAGS})
endif()
