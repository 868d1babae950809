# Google Benchmark programs (speed is measured here, never asserted in tests).
find_package(benchmark REQUIRED)
add_executable(kcgmm_bench em_bench.cpp image_bench.cpp)
target_link_libraries(kcgmm_bench PRIVATE kcgmm benchmark::benchmark)
target_include_directories(kcgmm_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
