# Header-only view for components that only need the sensor frame type (the plant's sensor model).
add_library(emb_controller_headers INTERFACE)
target_include_directories(emb_controller_headers INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The scalar type travels with the headers (real.h), also to an installed package's consumers:
# a consumer built with another emb::Real than the libraries would disagree on every struct.
if(EMB_REAL_FLOAT)
  target_compile_definitions(emb_controller_headers INTERFACE EMB_REAL_FLOAT=1)
endif()

add_library(emb_controller src/pid.cpp src/speed_observer.cpp src/cascade.cpp src/field_weakening.cpp
  src/fuzzy.cpp src/fuzzy_pid.cpp)
target_include_directories(emb_controller PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_controller PUBLIC emb_controller_headers PRIVATE emb_warnings)
