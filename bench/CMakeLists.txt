find_package(benchmark REQUIRED)

add_executable(silodem_reference_bench reference_scene.cpp)
target_link_libraries(silodem_reference_bench PRIVATE silodem_core)
target_compile_definitions(silodem_reference_bench PRIVATE SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(silodem_phase_bench phase_bench.cpp)
target_link_libraries(silodem_phase_bench PRIVATE silodem_core benchmark::benchmark)
target_compile_definitions(silodem_phase_bench PRIVATE SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
