# emb_node: the portable braking node (parameters and their derivation, the force-law family
# registry, BrakeNode, the actuator port, the force estimate). Depends on controller/, supervisor/ and
# estimator/ (fixed-size Eigen) only: no JSON,
# no CLI, no heap, no exceptions, no iostream (cmake/NoHeapCheck.cmake checks the objects).
add_library(emb_node src/node_params.cpp src/force_schedule.cpp src/families.cpp src/brake_node.cpp src/force_estimate_channel.cpp)
target_include_directories(emb_node PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_node PUBLIC emb_controller emb_supervisor emb_estimator PRIVATE emb_warnings)
