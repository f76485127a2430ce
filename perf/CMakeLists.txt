find_library(FUZZYLITE_LIBRARY fuzzylite REQUIRED)
add_executable(emb_perf bench_cascade.cpp bench_fuzzy.cpp bench_scenario.cpp bench_estimator.cpp)
target_link_libraries(emb_perf PRIVATE emb_testbench benchmark::benchmark emb_warnings)
# fuzzylite is a benchmark (and test) dependency only: the oracle we compare our engine against.
target_link_libraries(emb_perf PRIVATE ${FUZZYLITE_LIBRARY})
