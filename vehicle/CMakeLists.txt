# The vehicle around the four braking nodes (issue 20): longitudinal dynamics, tyres, grade. Bench-side
# physics like plant/: nothing of it runs on the brake's microcontroller.
add_library(emb_vehicle src/tyre.cpp src/vehicle.cpp)
target_include_directories(emb_vehicle PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_vehicle PRIVATE emb_warnings)
