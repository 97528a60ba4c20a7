# The SQLite store. The only place in the tree that writes SQL.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bc_layer_library(bc_db ${sources})
target_link_libraries(bc_db ${bc_db_KIND} bc_engine PkgConfig::SQLITE3 nlohmann_json::nlohmann_json)
