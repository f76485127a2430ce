# emb_can: the CAN codec (spec/emb.dbc), E2E Profile 1, the command link with its deadline, and
# the node runtime on the simulated plant; emb-node adds the SocketCAN socket and the clock.
add_library(emb_can
  src/e2e.cpp src/frames.cpp src/secoc.cpp src/command_link.cpp src/loop_timing.cpp src/node_runtime.cpp
  src/socketcan.cpp)
target_include_directories(emb_can PUBLIC include)
# AES-128-CMAC for SecOC (src/secoc.cpp): Debian libssl-dev.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
target_link_libraries(emb_can PUBLIC emb_supervisor emb_testbench PRIVATE OpenSSL::Crypto emb_warnings)

add_executable(emb-node apps/emb_node.cpp)
target_link_libraries(emb-node PRIVATE emb_can CLI11::CLI11 emb_warnings)
