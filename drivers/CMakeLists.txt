# Real and simulated hardware behind engine's interfaces.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_drivers ${sources})
target_link_libraries(bc_drivers ${bc_drivers_KIND} bc_engine ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json)
target_include_directories(bc_drivers SYSTEM ${bc_drivers_KIND} ${OpenCV_INCLUDE_DIRS})
