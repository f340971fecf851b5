# Writes OUT from IN with the current git commit (short, "-dirty" when tracked files differ from
# it, "unknown" outside a git checkout) and PROJECT_VERSION. Run at every build, not only at
# configure time, so a report never names an older commit than the code that wrote it;
# configure_file leaves OUT untouched when nothing changed, so nothing is recompiled then.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE GRANMIX_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRANMIX_GIT_COMMIT)
  set(GRANMIX_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git diff --quiet HEAD -- WORKING_DIRECTORY ${SRC} RESULT_VARIABLE dirty
                  OUTPUT_QUIET ERROR_QUIET)
  if(dirty EQUAL 1)
    string(APPEND GRANMIX_GIT_COMMIT "-dirty")
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)
