# emb_params: reading and writing a brake's parameters as JSON (the node's, the plant's and the
# sensors'), strict: unknown keys, wrong types, non-finite numbers and out-of-range values are
# errors naming the field. Host only (JSON, std::string, exceptions); the node never links it.
add_library(emb_params src/json_reader.cpp src/brake_params.cpp)
target_include_directories(emb_params PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_params PUBLIC emb_node emb_plant nlohmann_json::nlohmann_json PRIVATE fmt::fmt emb_warnings)
target_compile_definitions(emb_params PRIVATE EMB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EMB_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/emb_guard")
