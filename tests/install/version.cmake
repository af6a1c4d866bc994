# ctest install.version: `agglofit --version` names the project version and the revision that
# `git describe --always --dirty` gives for the source tree now ("unknown" outside a checkout).
#   cmake -DAGGLOFIT=... -DSOURCE_DIR=... -DVERSION=... -P version.cmake
execute_process(COMMAND ${AGGLOFIT} --version RESULT_VARIABLE status OUTPUT_VARIABLE out OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "agglofit --version: exit ${status}")
endif()
set(revision unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty WORKING_DIRECTORY ${SOURCE_DIR}
                  RESULT_VARIABLE git_status OUTPUT_VARIABLE described OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(git_status EQUAL 0)
    set(revision ${described})
  endif()
endif()
# The tree may have been edited since the build: the commit must agree, "-dirty" may differ.
string(REGEX REPLACE "-dirty$" "" commit "${revision}")
if(NOT out MATCHES "^agglofit ${VERSION} \\(git ${commit}(-dirty)?\\)$")
  message(FATAL_ERROR "agglofit --version printed '${out}'; expected 'agglofit ${VERSION} (git ${revision})'")
endif()
