# libFuzzer targets (clang only): the `fuzz` preset builds every library with
# -fsanitize=fuzzer-no-link,address,undefined and links these with -fsanitize=fuzzer.
foreach(target scenario_loader param_loader fuzzy_engine supervisor)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE emb_testbench)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
add_executable(fuzz_can_frame fuzz_can_frame.cpp)
target_link_libraries(fuzz_can_frame PRIVATE emb_can)
target_link_options(fuzz_can_frame PRIVATE -fsanitize=fuzzer,address,undefined)
