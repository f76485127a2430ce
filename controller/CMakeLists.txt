# Header-only view for components that only need the sensor frame type (the plant's sensor model).
add_library(emb_controller_headers INTERFACE)
target_include_directories(emb_controller_headers INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(emb_controller src/pid.cpp src/speed_observer.cpp src/cascade.cpp
  src/fuzzy.cpp src/fuzzy_pid.cpp)
target_include_directories(emb_controller PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_controller PRIVATE emb_warnings)
