add_library(emb_supervisor
  src/supervisor_core.c src/contact_calibration.cpp src/contact_tracking.cpp src/monitors.cpp src/supervisor.cpp src/thermal.cpp src/timings.cpp)
target_include_directories(emb_supervisor PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_supervisor PUBLIC emb_controller PRIVATE emb_warnings)
# The decision core is C99 (CMAKE_C_STANDARD, no extensions): issue 16 item 2, one translation unit
# for the C++ build, SPIN's pan.c and Frama-C.
