# emb_can: the portable CAN layer of the node: the codec (spec/emb.dbc), E2E Profile 1, SecOC, the
# command link with its deadline, the loop-timing histogram, and NodeRuntime (the node behind its
# actuator port). No bench, no JSON, no heap in the per-frame path. AES-128-CMAC comes from
# OpenSSL on the host (Debian libssl-dev) and from the software AES (aes_cmac_software.hpp, checked
# against OpenSSL) on the microcontroller, where a hardware AES driver could replace it.
set(emb_can_sources src/e2e.cpp src/frames.cpp src/secoc.cpp src/command_link.cpp src/loop_timing.cpp
    src/node_runtime.cpp src/aes_cmac_software.cpp)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # The microcontroller build: the software AES behind aesCmac(), and nothing of the Linux program.
  add_library(emb_can ${emb_can_sources} src/aes_cmac_target.cpp)
  target_include_directories(emb_can PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(emb_can PUBLIC emb_node PRIVATE emb_warnings)
  return()
endif()
add_library(emb_can ${emb_can_sources} src/aes_cmac_openssl.cpp)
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
