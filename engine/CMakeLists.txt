# The domain: types, interfaces, model, training, control loops, trial rules.
# Depends on Eigen and the standard library, and on OpenBLAS for the float
# GEMMs when BCSTATION_OPENBLAS (engine/nn/gemm.hpp).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_engine ${sources})
target_link_libraries(bc_engine ${bc_engine_KIND} Eigen3::Eigen Threads::Threads)
if(BCSTATION_OPENBLAS)
  target_link_libraries(bc_engine ${bc_engine_KIND} PkgConfig::OPENBLAS)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/nn/gemm.cpp PROPERTIES
                              COMPILE_DEFINITIONS BCSTATION_OPENBLAS)
endif()
