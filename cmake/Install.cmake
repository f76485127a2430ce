# `cmake --install`: emb-bench, emb-node, the parameter sets, the report script, every library with
# its headers, and the CMake package emb_guard, so that a firmware or test project can
#   find_package(emb_guard REQUIRED COMPONENTS node controller supervisor can)
#   target_link_libraries(app PRIVATE emb_guard::node emb_guard::can)
# (tests/consumer builds exactly that against an installed tree, ctest install_consumer).
include(CMakePackageConfigHelpers)

# Component name -> target. A component's dependencies come with it through the targets' links.
set(EMB_COMPONENTS controller supervisor node can plant estimator sim vehicle params testbench)
foreach(component IN LISTS EMB_COMPONENTS)
  set_target_properties(emb_${component} PROPERTIES EXPORT_NAME ${component})
endforeach()
set_target_properties(emb_controller_headers PROPERTIES EXPORT_NAME controller_headers)
set_target_properties(emb_warnings PROPERTIES EXPORT_NAME warnings)
set_target_properties(emb_can_app PROPERTIES EXPORT_NAME can_app)
set_target_properties(emb_pil_protocol PROPERTIES EXPORT_NAME pil_protocol)

install(TARGETS emb_warnings emb_controller_headers emb_controller emb_supervisor emb_node emb_can emb_plant
                emb_estimator emb_sim emb_vehicle emb_params emb_testbench emb_can_app emb_pil_protocol
        EXPORT emb_guard_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS emb-bench emb-vehicle emb-node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir controller supervisor node can plant estimator sim vehicle params testbench can/app target)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/params/table5.json ${PROJECT_SOURCE_DIR}/params/calibrated.json
              ${PROJECT_SOURCE_DIR}/params/calibrated_tuned.json ${PROJECT_SOURCE_DIR}/params/calibrated_tuned.tuning.json
              ${PROJECT_SOURCE_DIR}/params/calibrated_wide.json ${PROJECT_SOURCE_DIR}/params/calibrated_fw.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/emb_guard/params)
install(FILES ${PROJECT_SOURCE_DIR}/testbench/report.py ${PROJECT_SOURCE_DIR}/testbench/report_thermal.py
              ${PROJECT_SOURCE_DIR}/testbench/report_dc_link.py ${PROJECT_SOURCE_DIR}/testbench/report_vehicle.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/emb_guard)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/testbench/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/emb_guard/scenarios
        FILES_MATCHING PATTERN "env_*.json" PATTERN "thermal_*.json")

install(EXPORT emb_guard_targets NAMESPACE emb_guard:: FILE emb_guard-targets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emb_guard)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/emb_guard-config.cmake.in
  ${CMAKE_BINARY_DIR}/emb_guard-config.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emb_guard)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/emb_guard-config-version.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/emb_guard-config.cmake ${CMAKE_BINARY_DIR}/emb_guard-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emb_guard)
