# emb_estimator: the clamping-force estimator (issue 19). Portable like the node (no heap, no
# exceptions; cmake/NoHeapCheck.cmake); not yet part of the node nor of the Cortex-M4 build.
add_library(emb_estimator src/force_estimator.cpp src/cross_check.cpp)
target_include_directories(emb_estimator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_estimator PUBLIC emb_supervisor Eigen3::Eigen PRIVATE emb_warnings)
