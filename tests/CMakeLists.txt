include(GoogleTest)
# The one file compiled with this build's absolute paths (test_paths.hpp), so
# the test files themselves hit ccache from any clone folder.
add_library(bc_test_paths STATIC test_paths.cpp)
target_include_directories(bc_test_paths PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(bc_test_paths PRIVATE
    BC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    BC_BINARY="$<TARGET_FILE:bcstation>")

# One test binary per layer, mirroring the tree (tests/engine/lstm_test.cpp ...).
function(bc_test_binary name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} bc_test_paths GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

bc_test_binary(engine_tests engine bc_engine)
bc_test_binary(formats_tests formats bc_formats)
bc_test_binary(drivers_tests drivers bc_drivers ${OpenCV_LIBS})
bc_test_binary(db_tests db bc_db bc_drivers)
bc_test_binary(reports_tests reports bc_reports)
bc_test_binary(app_tests app bc_app)
bc_test_binary(fuzz_corpus_tests fuzz bc_db bc_formats bc_app)
if(BCSTATION_FUZZ)
  add_subdirectory(fuzz)
endif()

# The sanitizer build (BCSTATION_SANITIZE, BCSTATION_FUZZ): every test runs with
# the options below (ctest), reports fatal and written to sanitizer-reports/
# in the build folder, third-party leaks suppressed by sanitizer/lsan.supp.
# A report from any process, even one whose exit status no test sees, fails
# SanitizerReports.None, which runs after the rest (a fixture cleanup).
if(BCSTATION_SANITIZE OR BCSTATION_FUZZ)
  set(bc_reports_dir ${CMAKE_BINARY_DIR}/sanitizer-reports)
  set(BC_SANITIZER_ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:log_path=${bc_reports_dir}/asan"
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/lsan.supp:print_suppressions=0"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=${bc_reports_dir}/ubsan")
  set(BC_TEST_LISTS "")
  foreach(t engine_tests formats_tests drivers_tests db_tests reports_tests app_tests
          fuzz_corpus_tests)
    if(TARGET ${t})
      list(APPEND BC_TEST_LISTS ${t}_TESTS)
    endif()
  endforeach()
  configure_file(sanitizer/environment.cmake.in sanitizer_environment.cmake @ONLY)
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
               ${CMAKE_CURRENT_BINARY_DIR}/sanitizer_environment.cmake)
  add_test(NAME SanitizerReports.Clear COMMAND ${CMAKE_COMMAND} -E rm -rf ${bc_reports_dir})
  add_test(NAME SanitizerReports.None
           COMMAND ${CMAKE_COMMAND} -DDIR=${bc_reports_dir} -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/check_reports.cmake)
  set_tests_properties(SanitizerReports.Clear PROPERTIES FIXTURES_SETUP sanitizer_reports)
  set_tests_properties(SanitizerReports.None PROPERTIES FIXTURES_CLEANUP sanitizer_reports)
endif()

# Suites that run the real binary end to end (BinaryPath()) need it built first.
foreach(t db_tests app_tests formats_tests)
  if(TARGET ${t})
    add_dependencies(${t} bcstation)
  endif()
endforeach()

# Contact sheets of the default bench for people to look at (not run by ctest).
add_executable(bench_sheets drivers/sim/bench_sheets.cpp)
target_link_libraries(bench_sheets PRIVATE bc_drivers)
target_include_directories(bench_sheets PRIVATE ${CMAKE_SOURCE_DIR})
