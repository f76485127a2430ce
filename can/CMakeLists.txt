# emb_can: the portable CAN layer of the node: the codec (spec/emb.dbc), E2E Profile 1, SecOC, the
# command link with its deadline, the loop-timing histogram, and NodeRuntime (the node behind its
# actuator port). No bench, no JSON, no heap in the per-frame path. AES-128-CMAC comes from
# OpenSSL here (Debian libssl-dev); a target build would put its crypto driver behind aesCmac().
add_library(emb_can src/e2e.cpp src/frames.cpp src/secoc.cpp src/command_link.cpp src/loop_timing.cpp
  src/node_runtime.cpp)
target_include_directories(emb_can PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
target_link_libraries(emb_can PUBLIC emb_node PRIVATE OpenSSL::Crypto emb_warnings)

# emb_can_app: what only the Linux program needs: the SocketCAN socket and the simulated plant as
# the node's actuator (SimNode).
add_library(emb_can_app app/src/socketcan.cpp)
target_include_directories(emb_can_app PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/app/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_can_app PUBLIC emb_can emb_sim emb_params PRIVATE emb_warnings)

add_executable(emb-node app/emb_node.cpp)
target_link_libraries(emb-node PRIVATE emb_can_app CLI11::CLI11 emb_warnings)
