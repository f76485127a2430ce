# emb_estimator: the clamping-force estimator (issue 19). Portable like the node (no heap, no
# exceptions; cmake/NoHeapCheck.cmake); part of the node (node/force_estimate_channel.hpp) and of
# the Cortex-M4 build.
add_library(emb_estimator src/force_estimator.cpp src/cross_check.cpp)
target_include_directories(emb_estimator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_estimator PUBLIC emb_supervisor Eigen3::Eigen PRIVATE emb_warnings)
# The firmware has no assert handler (newlib's pulls in stdio, signal and malloc) and the Cortex-M4
# preset's -O2 does not define NDEBUG: Eigen's run-time index checks are left out there (every
# matrix here is fixed-size; the host builds keep them).
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  target_compile_definitions(emb_estimator PUBLIC EIGEN_NO_DEBUG)
endif()
