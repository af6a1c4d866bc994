# Writes OUT from IN (cmake/version.h.in) with PROJECT_VERSION and AGGLOFIT_GIT_REVISION, the
# `git describe --always --dirty` of SOURCE_DIR, or "unknown" without git or outside a checkout of
# this tree (a source archive). Run at every build (cmake -P), so a commit or an edit after the
# configure step shows; configure_file rewrites OUT only when its text changes, so nothing recompiles
# otherwise.
set(AGGLOFIT_GIT_REVISION unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --show-toplevel
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE top OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE top_status ERROR_QUIET)
  # Only this tree's own checkout: an archive unpacked inside some other repository is not it.
  if(top_status EQUAL 0)
    file(REAL_PATH "${top}" top)
    file(REAL_PATH "${SOURCE_DIR}" source)
  endif()
  if(top_status EQUAL 0 AND top STREQUAL source)
    execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                    WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE revision OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE status ERROR_QUIET)
    if(status EQUAL 0 AND revision)
      set(AGGLOFIT_GIT_REVISION ${revision})
    endif()
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)
