# Google Benchmark programs. Run by scripts/test.sh (briefly: --benchmark_min_time 0.5 and 0.05).
find_package(benchmark REQUIRED)

add_executable(bvh_parse_benchmark bvh_parse_benchmark.cc)
target_link_libraries(bvh_parse_benchmark PRIVATE mib_offline mib_compile_options
                                                  benchmark::benchmark)
target_compile_definitions(bvh_parse_benchmark PRIVATE MIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The in-betweening network's per-frame cost; shares the random models of the runtime tests.
add_executable(moe_network_benchmark moe_network_benchmark.cc)
target_link_libraries(moe_network_benchmark PRIVATE mib_runtime mib_compile_options
                                                    benchmark::benchmark)
target_include_directories(moe_network_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
