# libFuzzer targets, built only with -DMIB_BUILD_FUZZERS=ON and clang (the instrumentation of the
# libraries is set up in cmake/compiler_settings.cmake). Run with fuzz/run_fuzzer.sh.
add_executable(bvh_reader_fuzzer bvh_reader_fuzzer.cc)
target_link_libraries(bvh_reader_fuzzer PRIVATE mib_offline mib_compile_options)
target_compile_options(bvh_reader_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(bvh_reader_fuzzer PRIVATE -fsanitize=fuzzer)

# The model reader, on raw inputs and on edits of a valid model (from the runtime tests' helper).
add_executable(model_reader_fuzzer model_reader_fuzzer.cc)
target_link_libraries(model_reader_fuzzer PRIVATE mib_runtime mib_compile_options)
target_include_directories(model_reader_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(model_reader_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(model_reader_fuzzer PRIVATE -fsanitize=fuzzer)

# The residual interpolation model reader, on raw inputs and on edits of a valid small model.
add_executable(delta_model_reader_fuzzer delta_model_reader_fuzzer.cc)
target_link_libraries(delta_model_reader_fuzzer PRIVATE mib_runtime mib_compile_options)
target_compile_options(delta_model_reader_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(delta_model_reader_fuzzer PRIVATE -fsanitize=fuzzer)
