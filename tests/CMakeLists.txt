find_package(GTest REQUIRED)
file(GLOB VOLTEX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(voltex_tests ${VOLTEX_TEST_SOURCES})
target_compile_options(voltex_tests PRIVATE ${VOLTEX_WARNINGS})
target_link_libraries(voltex_tests PRIVATE voltex_core GTest::gtest GTest::gtest_main)
target_compile_definitions(voltex_tests PRIVATE
  VOLTEX_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output"
  VOLTEX_CLI="$<TARGET_FILE:voltex>")
add_dependencies(voltex_tests voltex)
include(GoogleTest)
# Validation layers are on for every test; a validation message fails the test (see
# tests/test_support.h). VK_ICD_FILENAMES is left to the environment so a GPU can be used.
gtest_discover_tests(voltex_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "VOLTEX_VALIDATION=1")
