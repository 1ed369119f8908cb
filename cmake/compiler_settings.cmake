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
  # libFuzzer needs clang. Everything is built with the sanitizers, so one build runs both the
  # sanitized tests and the fuzzers; the code the fuzzers exercise is also instrumented for
  # coverage (fuzz_coverage_allowlist.txt). Only the fuzz targets link libFuzzer's main
  # (fuzz/CMakeLists.txt adds -fsanitize=fuzzer there).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MIB_BUILD_FUZZERS needs clang, e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(MIB_FUZZ_COVERAGE_LIST ${PROJECT_SOURCE_DIR}/cmake/fuzz_coverage_allowlist.txt)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer
                      -fsanitize-coverage-allowlist=${MIB_FUZZ_COVERAGE_LIST})
  add_link_options(-fsanitize=address,undefined)
endif()
