find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so a test file is built and discovered on its own.
file(GLOB SILODEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${SILODEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE silodem_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SILODEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SILODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SILODEM_BINARY="$<TARGET_FILE:silodem>")
  add_dependencies(${name} silodem)
  # Two properties, not one two-item list: gtest_discover_tests splits a list into items.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2"
                                  ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:PASSIVE")
endforeach()

# Tests registered by hand (e.g. one case per thread count) live in their own file.
include(${CMAKE_CURRENT_SOURCE_DIR}/registered_tests.cmake OPTIONAL)
