add_library(emb_plant src/plant_params.cpp src/plant.cpp src/dc_link.cpp src/sensors.cpp src/stability.cpp)
target_include_directories(emb_plant PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_plant PUBLIC Eigen3::Eigen emb_controller_headers PRIVATE emb_warnings)
