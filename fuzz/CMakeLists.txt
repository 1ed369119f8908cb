# libFuzzer targets, built only with -DMIB_BUILD_FUZZERS=ON and clang (the instrumentation of the
# libraries is set up in cmake/compiler_settings.cmake). Run with fuzz/run_fuzzer.sh.
add_executable(bvh_reader_fuzzer bvh_reader_fuzzer.cc)
target_link_libraries(bvh_reader_fuzzer PRIVATE mib_offline mib_compile_options)
target_compile_options(bvh_reader_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(bvh_reader_fuzzer PRIVATE -fsanitize=fuzzer)
