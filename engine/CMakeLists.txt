# The domain: types, interfaces, model, training, control loops, trial rules.
# Depends on Eigen and the standard library only.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_engine ${sources})
target_link_libraries(bc_engine ${bc_engine_KIND} Eigen3::Eigen Threads::Threads)
