# libFuzzer targets for every file reader, built with ASan + UBSan (VKLABEL_FUZZ=ON, clang):
# tools/fuzz.sh builds and runs them (tools/test.sh for CI, 30 s each), docs/reliability.md.
function(vklabel_add_fuzzer target)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE ${ARGN})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endfunction()

foreach(target ply image klg mesh text_files)
  vklabel_add_fuzzer(${target} vklabel::io vklabel::mesh vklabel::scene)
endforeach()
# render's resume check (io::fileIsComplete) needs the io library alone.
vklabel_add_fuzzer(file_is_complete vklabel::io)
