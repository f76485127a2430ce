# emb_sim: the simulated brake (plant + sensors behind the node's actuator port, fault injection)
# and the one closed loop every driver runs.
add_library(emb_sim src/faults.cpp src/simulated_brake.cpp src/estimator_setup.cpp)
target_include_directories(emb_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_sim PUBLIC emb_node emb_plant emb_estimator PRIVATE emb_warnings)
