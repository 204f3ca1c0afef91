cmake_minimum_required(VERSION 3.22)
project(voltex VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(VOLTEX_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(VOLTEX_TESTS "Build the unit and render tests" ON)
option(VOLTEX_PEERS "Build stb_dxt and libsquish into 'bench compress --peers'" ON)
option(VOLTEX_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VOLTEX_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies VOLTEX_SANITIZE)" OFF)

if(VOLTEX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VOLTEX_FUZZ needs clang (libFuzzer): CXX=clang++-14 CC=clang-14")
  endif()
  set(VOLTEX_SANITIZE ON)
  # Coverage feedback for the fuzzer in every object; the fuzzer's main only in fuzz/.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(VOLTEX_SANITIZE)
  # Before any target, so the library, the app, the tests and the fuzz targets all get it.
  # No recovery: the first report aborts the process, so a test or CI step fails on it.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GDCM REQUIRED)   # DICOM series (libgdcm-dev)
find_package(TIFF REQUIRED)   # TIFF stacks (libtiff-dev)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)  # Debian libimgui-dev, GLFW + Vulkan backends
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # fast whole-buffer gunzip (libdeflate-dev)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(VOLTEX_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wno-missing-field-initializers)  # Vulkan create-info structs are zero-filled on purpose
if(VOLTEX_WERROR)
  list(APPEND VOLTEX_WARNINGS -Werror)
endif()

# --- Shaders: GLSL -> SPIR-V at build time, embedded as uint32_t arrays --------------------
file(GLOB VOLTEX_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.vert
     ${CMAKE_SOURCE_DIR}/shaders/*.frag ${CMAKE_SOURCE_DIR}/shaders/*.comp)
set(SPIRV_HEADERS)
foreach(shader ${VOLTEX_SHADERS})
  get_filename_component(name ${shader} NAME)
  string(REPLACE "." "_" var ${name})
  set(out ${CMAKE_BINARY_DIR}/generated/shaders/${var}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated/shaders
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 --vn spv_${var} -o ${out} ${shader}
    DEPENDS ${shader} VERBATIM)
  list(APPEND SPIRV_HEADERS ${out})
endforeach()
add_custom_target(voltex_shaders DEPENDS ${SPIRV_HEADERS})

# --- Library: everything but main() ---------------------------------------------------------
file(GLOB_RECURSE VOLTEX_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER VOLTEX_SOURCES EXCLUDE REGEX ".*/src/app/main\\.cpp$")
# Development aid: leave out work in progress, e.g. -DVOLTEX_EXCLUDE_REGEX="src/viewer/".
set(VOLTEX_EXCLUDE_REGEX "" CACHE STRING "regex of source files to leave out of voltex_core")
if(VOLTEX_EXCLUDE_REGEX)
  list(FILTER VOLTEX_SOURCES EXCLUDE REGEX "${VOLTEX_EXCLUDE_REGEX}")
endif()
add_library(voltex_core STATIC ${VOLTEX_SOURCES})
add_dependencies(voltex_core voltex_shaders)
target_include_directories(voltex_core PUBLIC ${CMAKE_SOURCE_DIR}/src
                           ${CMAKE_BINARY_DIR}/generated)
target_compile_options(voltex_core PRIVATE ${VOLTEX_WARNINGS})
target_compile_definitions(voltex_core PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS
  VOLTEX_SOURCE_DIR="${CMAKE_SOURCE_DIR}" VOLTEX_BINARY_DIR="${CMAKE_BINARY_DIR}" VOLTEX_VERSION="${PROJECT_VERSION}")
# Benchmarks print how they were built.
string(TOUPPER "${CMAKE_BUILD_TYPE}" VOLTEX_BUILD_TYPE_UPPER)
target_compile_definitions(voltex_core PRIVATE
  VOLTEX_BUILD_FLAGS="${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${VOLTEX_BUILD_TYPE_UPPER}}")
target_link_libraries(voltex_core PUBLIC Vulkan::Vulkan PNG::PNG ZLIB::ZLIB PkgConfig::LIBDEFLATE Threads::Threads
  glm::glm nlohmann_json::nlohmann_json PkgConfig::GLFW PkgConfig::IMGUI gdcmMSFF TIFF::TIFF)
if(VOLTEX_PEERS)
  # Debian's libsquish.pc names a broken include path, so find the library directly.
  find_library(SQUISH_LIBRARY squish)
  find_path(SQUISH_INCLUDE squish.h)
  find_path(STB_DXT_INCLUDE stb_dxt.h PATH_SUFFIXES stb)
  if(SQUISH_LIBRARY AND SQUISH_INCLUDE AND STB_DXT_INCLUDE)
    target_compile_definitions(voltex_core PRIVATE VOLTEX_HAVE_PEERS=1)
    target_include_directories(voltex_core PRIVATE ${SQUISH_INCLUDE})
    target_link_libraries(voltex_core PRIVATE ${SQUISH_LIBRARY})
  else()
    message(STATUS "stb_dxt or libsquish not found: 'bench compress --peers' disabled")
  endif()
endif()

# Real data from Debian packages where they are installed (third_party_notes/data.md). The
# InVesalius example CT comes inside a project archive (a gzipped tar of a plist and the
# voxels, int16 little-endian 256x256x108): its voxels are extracted once, here, into the
# build tree, for benchmarks and tests. Nothing is downloaded.
set(VOLTEX_INVESALIUS_CRANIUM /usr/share/doc/invesalius-examples/examples/Cranium.inv3)
set(VOLTEX_CRANIUM_RAW ${CMAKE_BINARY_DIR}/data/invesalius_cranium_256x256x108_int16le.raw)
if(EXISTS ${VOLTEX_INVESALIUS_CRANIUM} AND NOT EXISTS ${VOLTEX_CRANIUM_RAW})
  file(ARCHIVE_EXTRACT INPUT ${VOLTEX_INVESALIUS_CRANIUM} DESTINATION ${CMAKE_BINARY_DIR}/data/cranium
       PATTERNS "*/matrix.dat")
  file(GLOB VOLTEX_CRANIUM_MATRIX ${CMAKE_BINARY_DIR}/data/cranium/*/matrix.dat)
  file(RENAME ${VOLTEX_CRANIUM_MATRIX} ${VOLTEX_CRANIUM_RAW})
  file(REMOVE_RECURSE ${CMAKE_BINARY_DIR}/data/cranium)
endif()

add_executable(voltex src/app/main.cpp)
target_compile_options(voltex PRIVATE ${VOLTEX_WARNINGS})
target_link_libraries(voltex PRIVATE voltex_core)

# Micro-benchmarks of the BC3 block kernels (Google Benchmark, libbenchmark-dev): built when
# the library is there, run by hand (build/voltex_microbench), never by ctest. Not in the
# sanitizer build, whose timings would mean nothing.
find_package(benchmark QUIET)
if(benchmark_FOUND AND NOT VOLTEX_SANITIZE)
  add_executable(voltex_microbench microbench/bc3_block_bench.cpp microbench/tf_tables_bench.cpp
                 microbench/gunzip_bench.cpp microbench/slice_geometry_bench.cpp
                 microbench/volume_scan_bench.cpp microbench/classify_bench.cpp
                 microbench/resample_bench.cpp microbench/scalar_fields_bench.cpp)
  target_compile_options(voltex_microbench PRIVATE ${VOLTEX_WARNINGS})
  target_link_libraries(voltex_microbench PRIVATE voltex_core benchmark::benchmark)
endif()

if(VOLTEX_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VOLTEX_FUZZ)
  add_subdirectory(fuzz)
endif()
