add_library(emb_supervisor
  src/supervisor_core.cpp src/contact_calibration.cpp src/monitors.cpp src/supervisor.cpp src/timings.cpp)
target_include_directories(emb_supervisor PUBLIC include)
target_link_libraries(emb_supervisor PUBLIC emb_controller PRIVATE emb_warnings)
