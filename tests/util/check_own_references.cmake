# The project cites only itself: docs/*.md and their sections, and the paper by its equation
# numbers (docs/architecture.md, "Conventions"). This check covers the whole tree: every file
# git tracks, nothing excluded. It fails, listing the files, when one of them names the external
# reference notes the code was once checked against or a path beside the repository.
#
#   cmake -DSOURCE_DIR=<checkout> -P check_own_references.cmake
#
# Without git or outside a git work tree (a source archive) there is no list of tracked files:
# it prints "SKIPPED: ..." and the test is reported as skipped.

# Each pattern is written so that this file does not match it.
set(pattern "CONTROL[.]md|DESIGN[.]md|[.][.]/shared|shared/referenc[e]")

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_own_references: pass -DSOURCE_DIR=<checkout>")
endif()
find_program(GIT_EXECUTABLE git)
if(NOT GIT_EXECUTABLE)
  message("SKIPPED: git is not installed")
  return()
endif()
execute_process(
  COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --is-inside-work-tree
  RESULT_VARIABLE inside
  OUTPUT_QUIET ERROR_QUIET)
if(NOT inside EQUAL 0)
  message("SKIPPED: ${SOURCE_DIR} is not a git work tree")
  return()
endif()

# git grep: exit 0 = matches, 1 = none, anything else = an error.
set(grep "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" -c core.quotepath=off grep --no-color -I -E -e
         "${pattern}")
execute_process(
  COMMAND ${grep} -c -- .
  RESULT_VARIABLE status
  OUTPUT_VARIABLE counts
  ERROR_VARIABLE error)
if(status EQUAL 1)
  message("No tracked file cites a file outside the repository.")
  return()
endif()
if(NOT status EQUAL 0)
  message(FATAL_ERROR "check_own_references: git grep failed (${status}): ${error}")
endif()
execute_process(COMMAND ${grep} -n -- . OUTPUT_VARIABLE lines)

string(STRIP "${counts}" counts)
string(REPLACE "\n" ";" counts "${counts}")
list(LENGTH counts file_count)
set(files "")
set(total 0)
foreach(entry IN LISTS counts)
  string(REGEX MATCH "^(.*):([0-9]+)$" _ "${entry}")
  string(APPEND files "  ${CMAKE_MATCH_1} (${CMAKE_MATCH_2})\n")
  math(EXPR total "${total} + ${CMAKE_MATCH_2}")
endforeach()
message("Places that cite files outside the repository:\n${lines}")
message(FATAL_ERROR
  "${file_count} tracked files (${total} places) cite files outside the repository; cite "
  "docs/*.md and their sections instead, with what they rely on stated there:\n${files}")
