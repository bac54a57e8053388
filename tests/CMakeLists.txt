find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SILODEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(silodem_tests ${SILODEM_TEST_SOURCES})
target_link_libraries(silodem_tests PRIVATE silodem_core GTest::gtest_main)
target_compile_definitions(silodem_tests PRIVATE
  SILODEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SILODEM_BINARY="$<TARGET_FILE:silodem>")
add_dependencies(silodem_tests silodem)
gtest_discover_tests(silodem_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2")
