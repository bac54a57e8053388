find_package(benchmark REQUIRED)

add_executable(silodem_reference_bench reference_scene.cpp)
target_link_libraries(silodem_reference_bench PRIVATE silodem_core)
target_compile_definitions(silodem_reference_bench PRIVATE SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(silodem_phase_bench phase_bench.cpp)
target_link_libraries(silodem_phase_bench PRIVATE silodem_core benchmark::benchmark)
target_compile_definitions(silodem_phase_bench PRIVATE SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(silodem_indexed_load_bench indexed_load_bench.cpp)
target_link_libraries(silodem_indexed_load_bench PRIVATE benchmark::benchmark)

add_executable(silodem_param_ab param_ab.cpp)
target_link_libraries(silodem_param_ab PRIVATE silodem_core)
target_compile_definitions(silodem_param_ab PRIVATE SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(silodem_cache_latency_bench cache_latency_bench.cpp)
target_link_libraries(silodem_cache_latency_bench PRIVATE benchmark::benchmark)

find_package(Threads REQUIRED)
add_executable(silodem_core_latency_bench core_latency_bench.cpp)
target_link_libraries(silodem_core_latency_bench PRIVATE CLI11::CLI11 Threads::Threads)

add_executable(silodem_divider_bench divider_bench.cpp)
target_link_libraries(silodem_divider_bench PRIVATE benchmark::benchmark)

add_executable(silodem_prefetch_spill_bench prefetch_spill_bench.cpp)
target_link_libraries(silodem_prefetch_spill_bench PRIVATE CLI11::CLI11 Threads::Threads)
