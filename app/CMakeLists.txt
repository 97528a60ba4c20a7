# The bcstation binary: CLI subcommands and the ncurses console. Everything but
# main() lives in bc_app so tests can drive commands and screens headless.
file(GLOB_RECURSE BC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM BC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(bc_app STATIC ${BC_APP_SOURCES})
target_include_directories(bc_app PUBLIC ${CMAKE_SOURCE_DIR})
# The version only where it is read, and the commit it was built from in a
# header made at every build (bc_git_version), so a new commit recompiles two
# files, not the whole app.
set_source_files_properties(cli/cli.cpp services/provenance.cpp PROPERTIES
    COMPILE_DEFINITIONS "BCSTATION_VERSION=\"${PROJECT_VERSION}\""
    INCLUDE_DIRECTORIES ${CMAKE_BINARY_DIR}/generated)
add_dependencies(bc_app bc_git_version)
target_link_libraries(bc_app PUBLIC bc_reports bc_db bc_drivers bc_formats bc_engine CLI11::CLI11
                             nlohmann_json::nlohmann_json ${CURSES_LIBRARIES} ${OpenCV_LIBS})
target_include_directories(bc_app SYSTEM PRIVATE ${CURSES_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

add_executable(bcstation main.cpp)
target_link_libraries(bcstation PRIVATE bc_app)
set_target_properties(bcstation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
