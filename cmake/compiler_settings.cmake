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
if(MIB_BUILD_FUZZERS)
  # libFuzzer needs clang. Everything the fuzz targets link (mib_core, mib_offline) is instrumented
  # for coverage and built with the sanitizers; only the fuzz targets themselves link libFuzzer's
  # main (fuzz/CMakeLists.txt adds -fsanitize=fuzzer there).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MIB_BUILD_FUZZERS needs clang, e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
