# Property tests: RapidCheck (Debian librapidcheck-dev, a static library without a CMake package)
# inside Catch2. RC_PARAMS sets the number of cases: 200 in CI (below), more with ci/properties.
find_library(RAPIDCHECK_LIBRARY rapidcheck REQUIRED)
add_executable(emb_property_tests $<TARGET_OBJECTS:emb_catch_main>
  harness.cpp test_closed_loop_properties.cpp test_envelope_properties.cpp test_force_range_properties.cpp test_command_bridging_properties.cpp
  test_supervisor_model.cpp test_thermal_properties.cpp test_dc_link_properties.cpp test_cross_check_properties.cpp
  test_stale_calibration_properties.cpp)
target_link_libraries(emb_property_tests PRIVATE emb_testbench emb_can_app ${RAPIDCHECK_LIBRARY} Catch2::Catch2)
# CI runs a fixed seed, so that a landing is reproducible; ci/properties runs fresh seeds.
set(EMB_PROPERTY_CASES 200 CACHE STRING "RapidCheck max_success per property in ctest")
set(EMB_PROPERTY_SEED 20261212 CACHE STRING "RapidCheck seed in ctest")
catch_discover_tests(emb_property_tests
  PROPERTIES ENVIRONMENT "RC_PARAMS=max_success=${EMB_PROPERTY_CASES} seed=${EMB_PROPERTY_SEED}"
  EXTRA_ARGS --warn NoTests REPORTER junit OUTPUT_DIR ${CMAKE_BINARY_DIR}/junit OUTPUT_PREFIX "property-" OUTPUT_SUFFIX ".xml")
