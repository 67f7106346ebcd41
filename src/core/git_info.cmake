# Writes OUT (a C++ file) with the commit of SRC and whether the tree is
# dirty; configure_file leaves OUT untouched when nothing changed. The
# harness's committed outputs (results/) do not count: make experiments
# rewrites them in place, and a build after it (make reproducibility's
# rerun) would otherwise call the same sources dirty. (paper/'s generated
# files are untracked, which --untracked-files=no already ignores.)
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE RADFMM_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RADFMM_GIT_COMMIT)
  set(RADFMM_GIT_COMMIT "unknown")
endif()
execute_process(COMMAND git status --porcelain --untracked-files=no --
  . ":(exclude)results"
  WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE _status ERROR_QUIET)
if(_status)
  set(RADFMM_GIT_DIRTY true)
else()
  set(RADFMM_GIT_DIRTY false)
endif()
configure_file(${SRC}/src/core/git_info.cpp.in ${OUT} @ONLY)
