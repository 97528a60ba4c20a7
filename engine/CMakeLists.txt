# The domain: types, interfaces, model, training, control loops, trial rules.
# Depends on Eigen and the standard library, and on OpenBLAS for the float
# GEMMs when BCSTATION_OPENBLAS (engine/nn/gemm.hpp).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_engine ${sources})
target_link_libraries(bc_engine ${bc_engine_KIND} Eigen3::Eigen Threads::Threads)
if(BCSTATION_OPENBLAS)
  # Only gemm.cpp includes cblas.h: the header folder and the define stay on
  # that one file, so no other file's command line (and ccache key) changes.
  target_link_libraries(bc_engine PRIVATE ${OPENBLAS_LINK_LIBRARIES})
  # -isystem: OpenBLAS's header is C (it uses _Complex), which -Wpedantic
  # would reject in C++ under -Werror.
  list(TRANSFORM OPENBLAS_INCLUDE_DIRS PREPEND "-isystem" OUTPUT_VARIABLE openblas_includes)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/nn/gemm.cpp PROPERTIES
                              COMPILE_OPTIONS "${openblas_includes}"
                              COMPILE_DEFINITIONS BCSTATION_OPENBLAS)
endif()
# Adam's update calls std::sqrt on every parameter; with errno semantics GCC
# keeps that loop scalar. The argument is a second moment (never negative),
# so errno is never set and the vectorised loop computes the same bits
# (vsqrtps is correctly rounded, as sqrtss is).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/nn/adam.cpp PROPERTIES
                            COMPILE_OPTIONS -fno-math-errno)
