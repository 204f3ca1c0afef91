find_package(GTest REQUIRED)
file(GLOB VOLTEX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER VOLTEX_TEST_SOURCES EXCLUDE REGEX ".*/bc3_scalar_reference\\.cpp$")
add_executable(voltex_tests ${VOLTEX_TEST_SOURCES})
# The scalar BC3 kernels as a reference for the SSE2 ones: the encoder built again with
# VOLTEX_BC_SCALAR, its namespace renamed (tests/bc3_scalar_reference.cpp).
add_library(voltex_bc3_scalar STATIC ${CMAKE_CURRENT_SOURCE_DIR}/bc3_scalar_reference.cpp
            ${CMAKE_SOURCE_DIR}/src/codec/bc3_encode.cpp ${CMAKE_SOURCE_DIR}/src/codec/bc4_encode.cpp
            ${CMAKE_SOURCE_DIR}/src/util/worker_pool.cpp)
target_include_directories(voltex_bc3_scalar PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(voltex_bc3_scalar PRIVATE VOLTEX_BC_SCALAR voltex=voltex_scalar)
target_compile_options(voltex_bc3_scalar PRIVATE ${VOLTEX_WARNINGS})
target_link_libraries(voltex_bc3_scalar PRIVATE Threads::Threads)
target_compile_options(voltex_tests PRIVATE ${VOLTEX_WARNINGS})
target_link_libraries(voltex_tests PRIVATE voltex_core voltex_bc3_scalar GTest::gtest GTest::gtest_main)
target_compile_definitions(voltex_tests PRIVATE
  VOLTEX_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output"
  VOLTEX_CLI="$<TARGET_FILE:voltex>")
add_dependencies(voltex_tests voltex)
include(GoogleTest)
# Validation layers are on for every test; a validation message fails the test (see
# tests/test_support.h). VK_ICD_FILENAMES is left to the environment so a GPU can be used.
gtest_discover_tests(voltex_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "VOLTEX_VALIDATION=1")
