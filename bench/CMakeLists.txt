# Google Benchmark programs. Run by scripts/test.sh with --benchmark_min_time=0.5.
find_package(benchmark REQUIRED)

add_executable(bvh_parse_benchmark bvh_parse_benchmark.cc)
target_link_libraries(bvh_parse_benchmark PRIVATE mib_offline mib_compile_options
                                                  benchmark::benchmark)
target_compile_definitions(bvh_parse_benchmark PRIVATE MIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
