# File formats the station exchanges with other tools: .safetensors models
# (PyTorch's state_dict names) read and written with nlohmann-json. Above the
# engine, so its layers stay free of I/O; the engine keeps only the tensor
# layout conversion (network.hpp EngineToTorch / TorchToEngine).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_formats ${sources})
target_link_libraries(bc_formats ${bc_formats_KIND} bc_engine nlohmann_json::nlohmann_json)
