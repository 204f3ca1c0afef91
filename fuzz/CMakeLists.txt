# libFuzzer targets, one per parser, and the seed-corpus generator. Built only with
# -DVOLTEX_FUZZ=ON (clang); scripts/fuzz.sh builds, seeds, replays regressions and runs them.
set(VOLTEX_FUZZ_TARGETS nrrd nifti raw dicom tiff ktx2 scene tf suite)
set(VOLTEX_FUZZ_TARGETS ${VOLTEX_FUZZ_TARGETS} PARENT_SCOPE)
add_custom_target(fuzz_all)
foreach(t ${VOLTEX_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE voltex_core)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${t})
endforeach()

find_package(GTest REQUIRED)  # the slice writers report failures through gtest's macros
add_executable(fuzz_make_seeds make_seeds.cpp ${CMAKE_SOURCE_DIR}/tests/slice_writers.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(fuzz_make_seeds PRIVATE voltex_core GTest::gtest)
add_dependencies(fuzz_all fuzz_make_seeds)
