file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/junit)
# Catch2's own main is third-party code: built without our -Werror set (GCC 12 with ASan reports a
# false maybe-uninitialized inside <regex> there).
add_library(emb_catch_main OBJECT main.cpp)
target_link_libraries(emb_catch_main PRIVATE Catch2::Catch2)
add_executable(emb_unit_tests $<TARGET_OBJECTS:emb_catch_main>
  test_plant.cpp test_sensors.cpp test_pid.cpp test_cascade.cpp test_closed_loop.cpp test_campaign.cpp test_envelope.cpp test_bound_fw.cpp test_field_weakening.cpp test_thermal.cpp test_thermal_closed_loop.cpp test_dc_link.cpp test_campaign_shards.cpp test_tune_parallel.cpp test_force_schedule.cpp test_fuzzy_authority.cpp
  test_scenario.cpp test_metrics.cpp test_supervisor_core.cpp test_supervisor.cpp test_fuzzy_pid.cpp
  test_can_e2e.cpp test_can_frames.cpp test_node_runtime.cpp test_emb_node_cli.cpp
  test_controller_rejects.cpp test_supervisor_rejects.cpp test_hardening.cpp test_can_secoc.cpp
  test_bench_io.cpp test_params_fields.cpp test_diagnostic.cpp test_sincos.cpp test_mcdc_controller.cpp
  test_mcdc_supervisor.cpp test_vehicle.cpp test_vehicle_stop.cpp test_force_estimator.cpp test_cross_check.cpp
  explore_cross_check.cpp test_contact_tracking.cpp test_force_by_estimate.cpp)
target_link_libraries(emb_unit_tests PRIVATE emb_testbench emb_can_app emb_vehicle Catch2::Catch2 emb_warnings)
# GCC 12 with ASan reports a false maybe-uninitialized inside <regex> (std::function in its NFA),
# used by the DBC reader of this test; the same false positive as in Catch2's main above.
set_source_files_properties(test_can_frames.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_compile_definitions(emb_unit_tests PRIVATE EMB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EMB_NODE_PATH="$<TARGET_FILE:emb-node>")
add_dependencies(emb_unit_tests emb-node)
# JUnit XML per test case for CI systems (evidence issue reads these).
catch_discover_tests(emb_unit_tests
  EXTRA_ARGS --warn NoTests REPORTER junit OUTPUT_DIR ${CMAKE_BINARY_DIR}/junit OUTPUT_PREFIX "unit-" OUTPUT_SUFFIX ".xml")

# The fuzzy oracle tests link fuzzylite (Debian libfuzzylite-dev); the controller never does.
find_library(FUZZYLITE_LIBRARY fuzzylite REQUIRED)
add_executable(emb_fuzzy_oracle_tests $<TARGET_OBJECTS:emb_catch_main> test_fuzzy_oracle.cpp)
target_link_libraries(emb_fuzzy_oracle_tests PRIVATE emb_controller ${FUZZYLITE_LIBRARY} Catch2::Catch2)
catch_discover_tests(emb_fuzzy_oracle_tests
  EXTRA_ARGS --warn NoTests REPORTER junit OUTPUT_DIR ${CMAKE_BINARY_DIR}/junit OUTPUT_PREFIX "fuzzy-" OUTPUT_SUFFIX ".xml")

# Zero allocations in the node's step: its own binary, with a counting global operator new. Under
# AddressSanitizer the sanitizer owns operator new, so the count cannot be taken: the test is not
# built there, and a test that ctest reports as skipped stands in its place (not a silent pass).
if(CMAKE_CXX_FLAGS MATCHES "sanitize=[a-z,]*address")
  add_test(NAME no_alloc_not_counted_under_asan COMMAND sh -c "echo 'skipped: AddressSanitizer owns operator new, allocations are counted in the release build'; exit 77")
  set_tests_properties(no_alloc_not_counted_under_asan PROPERTIES SKIP_RETURN_CODE 77)
else()
  add_executable(emb_no_alloc_tests $<TARGET_OBJECTS:emb_catch_main> test_no_alloc.cpp)
  target_link_libraries(emb_no_alloc_tests PRIVATE emb_testbench Catch2::Catch2 emb_warnings)
  # GCC 12 pairs the inlined replacement delete (free) with the built-in new and warns falsely: both
  # replacements use malloc/free.
  target_compile_options(emb_no_alloc_tests PRIVATE -Wno-mismatched-new-delete)
  catch_discover_tests(emb_no_alloc_tests
    EXTRA_ARGS --warn NoTests REPORTER junit OUTPUT_DIR ${CMAKE_BINARY_DIR}/junit OUTPUT_PREFIX "noalloc-" OUTPUT_SUFFIX ".xml")
endif()

add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:emb-bench>)

# Traceability: every requirement names verifications that exist (spec/check_requirements.py), and
# the checker does catch a requirement whose only test tag nobody carries.
add_test(NAME requirements_trace COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/spec/check_requirements.py)
add_test(NAME requirements_trace_detects_gap COMMAND bash -c
  "sed 's/\\[SUP-021\\]/[SUP-921]/' ${PROJECT_SOURCE_DIR}/spec/requirements.yaml > ${CMAKE_BINARY_DIR}/broken_requirements.yaml && /usr/bin/python3 ${PROJECT_SOURCE_DIR}/spec/check_requirements.py ${CMAKE_BINARY_DIR}/broken_requirements.yaml | grep -q 'SUP-021: no test carries the tag \\[SUP-921\\]'")

# The evidence bundle's gate (evidence/test_gate.py): a healthy synthetic run passes and each single
# defect (tag removed, property broken, mutant survived, coverage low, ...) names its requirement.
add_test(NAME evidence_gate COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/evidence/test_gate.py)
# The browser check of the evidence page can fail: a missing image, a console error, an exception, a
# zero-size SVG and a contradicted verdict each fail it (evidence/test_browser_check.py, headless Chromium).
# The mutant enumeration of ci/mutation (tests/mutation/mutants.py): no comment or string mutated,
# stable ids, a reproducible stratified sample.
# The sharded property campaign (issue 18 item 1): merge of 4 shards == serial; refusals.
add_test(NAME property_campaign_shards COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/properties/test_campaign.py
         $<TARGET_FILE:emb_property_tests>)
# The closed loop's results against the golden run of the build before the speed-up (issue 18 item 3,
# tests/throughput/golden.py): 270 runs, 20 s on 2 cores. The golden file is GCC's double Release
# build's, bit for bit; other compilers, float and instrumented builds round differently, and the
# closed loop turns a last-bit difference into a reading on the neighbouring sensor level.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT EMB_REAL_FLOAT
   AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_test(NAME closed_loop_golden COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/throughput/golden.py
           --bench $<TARGET_FILE:emb-bench> --report ${CMAKE_BINARY_DIR}/closed_loop_golden.json)
endif()
# The vehicle report's smoke run (issue 20): laden 7 m/s stops, JSON, markdown and plots; ~30 s.
add_test(NAME vehicle_report_quick COMMAND $<TARGET_FILE:emb-vehicle> report --quick --out ${CMAKE_BINARY_DIR}/vehicle_quick)
add_test(NAME mutation_enumeration COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/mutation/test_mutants.py)
add_test(NAME browser_check_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/evidence/test_browser_check.py)

# The no-heap check can fail: a library with one `new` in it (never linked anywhere) is refused.
add_library(emb_no_heap_canary STATIC no_heap_canary.cpp)
set_target_properties(emb_no_heap_canary PROPERTIES EXCLUDE_FROM_ALL OFF)
add_test(NAME no_heap_check_refuses_new COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
  -DARCHIVE=$<TARGET_FILE:emb_no_heap_canary> -DNAME=emb_no_heap_canary -P ${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake)
set_tests_properties(no_heap_check_refuses_new PROPERTIES PASS_REGULAR_EXPRESSION "_Znwm")

# ci/lint's format check fails on a mis-formatted file (a copy of a source with its indentation broken).
add_test(NAME lint_refuses_misformatted_file COMMAND bash -c
  "sed 's/^  //' ${PROJECT_SOURCE_DIR}/node/src/families.cpp > ${CMAKE_BINARY_DIR}/misformatted.cpp && ! ${PROJECT_SOURCE_DIR}/ci/lint --format ${CMAKE_BINARY_DIR}/misformatted.cpp && ${PROJECT_SOURCE_DIR}/ci/lint --format ${PROJECT_SOURCE_DIR}/node/src/families.cpp")

# The installed package: a consumer project finds emb_guard's portable components and links
# nothing of the bench (tests/consumer/run.sh).
# The consumer is built with this build's compiler and flags (a sanitizer build's libraries need the
# sanitizer's runtime at the consumer's link too).
add_test(NAME install_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
  ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_FLAGS}" "${CMAKE_EXE_LINKER_FLAGS}")
