# Run at every build (the bc_git_version target): writes OUT, a header that
# defines BCSTATION_GIT_VERSION as `git describe --always --dirty --tags` of
# SRC, rewriting it only when that changed, so the version stored with every
# model and trial is the commit the binary was built from, not the one the
# build folder was configured at, and an unchanged tree recompiles nothing.
execute_process(
  COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE version
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT version)
  set(version "unknown")
endif()
set(text "#pragma once\n#define BCSTATION_GIT_VERSION \"${version}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
