# Table I and exports built from stored records (never SQL).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_reports ${sources})
target_link_libraries(bc_reports ${bc_reports_KIND} bc_db bc_engine)
# PLplot's headers are C and not ours to warn about.
target_include_directories(bc_reports SYSTEM PRIVATE ${PLPLOT_INCLUDE_DIRS})
target_link_libraries(bc_reports PRIVATE PkgConfig::PLPLOT)
