add_executable(emb_perf bench_cascade.cpp)
target_link_libraries(emb_perf PRIVATE emb_testbench benchmark::benchmark emb_warnings)
