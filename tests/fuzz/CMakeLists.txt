# libFuzzer targets for every file reader, built with ASan + UBSan (VKLABEL_FUZZ=ON, clang):
# tools/fuzz.sh builds and runs them (tools/test.sh for CI, 30 s each), docs/reliability.md.
foreach(target ply image klg mesh text_files)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE vklabel::io vklabel::mesh vklabel::scene)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
