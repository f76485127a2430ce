add_library(emb_testbench
  src/scenario.cpp src/builtin_scenarios.cpp src/metrics.cpp src/simulation.cpp src/output_file.cpp
  src/bound.cpp src/campaign.cpp src/campaign_plants.cpp src/campaign_summary.cpp src/compare.cpp src/fault_checks.cpp src/tune.cpp src/tune_all.cpp src/pil_node.cpp
  src/vehicle_stop.cpp src/vehicle_report.cpp src/estimator_accuracy.cpp src/estimator_drift.cpp)
target_include_directories(emb_testbench PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_testbench PUBLIC emb_params emb_sim emb_vehicle emb_pil_protocol nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE emb_warnings)

add_executable(emb-bench apps/emb_bench.cpp)
target_link_libraries(emb-bench PRIVATE emb_testbench CLI11::CLI11 emb_warnings)

# Four braking nodes on a mine vehicle (issue 20): one stop, or the whole report.
add_executable(emb-vehicle apps/emb_vehicle.cpp)
target_link_libraries(emb-vehicle PRIVATE emb_testbench CLI11::CLI11 emb_warnings)
