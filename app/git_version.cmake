# Run at every build (app/CMakeLists.txt, target dptune_git_version): writes OUT with the source
# tree's git commit, "-dirty" when it has changes, "unknown" outside a git checkout. The
# environment variable DPTUNE_GIT_HASH, when set, names it instead (a container image is built
# from a context without .git: scripts/containers passes the checkout's). The file is rewritten
# only when its text changes, so an unchanged tree rebuilds nothing.
if(NOT "$ENV{DPTUNE_GIT_HASH}" STREQUAL "")
  string(REGEX REPLACE "[^0-9A-Za-z._-]" "" hash "$ENV{DPTUNE_GIT_HASH}")
else()
  execute_process(COMMAND git -C "${SRC}" rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE hash OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE failed ERROR_QUIET)
  if(NOT failed AND NOT hash STREQUAL "")
    execute_process(COMMAND git -C "${SRC}" diff --quiet HEAD -- RESULT_VARIABLE dirty ERROR_QUIET)
    if(dirty)
      set(hash "${hash}-dirty")
    endif()
  endif()
endif()
if(hash STREQUAL "")
  set(hash "unknown")
endif()
set(text "#pragma once\n#define DPTUNE_GIT_HASH \"${hash}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
