# A firmware-like project built against an installed emb_guard (ctest install_consumer): only the
# portable components, so its link line must carry no test bench, JSON or CLI11 library.
cmake_minimum_required(VERSION 3.25)
project(emb_guard_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(emb_guard 0.1 REQUIRED COMPONENTS node controller supervisor can)
add_executable(node_consumer main.cpp)
target_link_libraries(node_consumer PRIVATE emb_guard::node emb_guard::can)
