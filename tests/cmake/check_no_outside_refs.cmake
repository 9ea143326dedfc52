# cmake -DSRC=<source dir> [-DGIT=<git>] -P check_no_outside_refs.cmake
# cmake -DSELFTEST=<empty work dir> -P check_no_outside_refs.cmake
#
# The code, headers, help texts, build files, scripts and docs must stand on their own in a user's clone: no
# pointer to the development machines' design file (its name, "DESIGN" as a word, section numbers "§N"), to
# the folder beside the checkout (../shared, shared/data) or to tracker issues ("issue N"). The conventions
# they rely on are in docs/conventions.md. Fails naming file:line for each hit.
#
# Scanned: the files git tracks under include/ core/ plugins/ ports/ tools/ tests/ docs/ cmake/ scripts/ .ci/
# and README.md, CMakeLists.txt (without git: every file there), except tests/data/ (third-party files and
# tests/data/SOURCES.md, which names upstream repositories) and binary files. This file is skipped too: it
# has to spell the patterns.
#
# SELFTEST: writes a small tree with one hit of each pattern and one allowed line, scans it and fails
# unless exactly the expected hits are reported.

cmake_minimum_required(VERSION 3.20)

# name | regex (CMake regex, matched against one line)
set(_pat_names design_file design_word section issue up_shared shared_data)
set(_pat_design_file "DESIGN\\.md")
set(_pat_design_word "(^|[^A-Za-z0-9_])DESIGN([^A-Za-z0-9_]|$)")
set(_pat_section "§ ?[0-9]")
set(_pat_issue "[Ii]ssue #?[0-9]")
set(_pat_up_shared "\\.\\./shared")
set(_pat_shared_data "shared/data")

# Allowed: a file, a pattern name and a regex the whole line must match; keep each entry as narrow as possible.
# .ci/steps/10-clone-alone.sh proves the README's commands pass on a clone with no ../shared beside it: it
# has to name that folder to check it is absent (its header comment and the check itself).
set(_allow_n 2)
set(_allow_file_1 ".ci/steps/10-clone-alone.sh")
set(_allow_pat_1 up_shared)
set(_allow_re_1 "^# .*\\(no \\.\\./shared, no other checkout\\): what a$")
set(_allow_file_2 ".ci/steps/10-clone-alone.sh")
set(_allow_pat_2 up_shared)
set(_allow_re_2 "^if \\[ -e \"\\$dst/\\.\\./shared\" \\] \\|\\| \\[ -e \"\\$dst/\\.\\./\\.\\./shared\" \\]; then ")

set(_self "tests/cmake/check_no_outside_refs.cmake")
set(_binary_ext "\\.(exr|png|jpg|jpeg|glb|bin|drc|ltcmlp|a|o|so|gz|zip)$")

# _scan(<root> <relative files...>): sets _hits to one "file:line: (patterns) text" line per offending line,
# _keys to "file:line: pattern" lines (strings, not lists: a line of text may hold unbalanced brackets) and
# _n_hits to the number of offending lines (parent scope).
function(_scan root)
  set(hits "")
  set(keys "")
  set(n_hits 0)
  set(any "")
  foreach(n IN LISTS _pat_names)
    if(any)
      string(APPEND any "|")
    endif()
    string(APPEND any "${_pat_${n}}")
  endforeach()
  foreach(rel IN LISTS ARGN)
    if(rel STREQUAL _self OR rel MATCHES "^tests/data/" OR rel MATCHES "${_binary_ext}"
       OR NOT EXISTS "${root}/${rel}" OR IS_DIRECTORY "${root}/${rel}")
      continue()
    endif()
    file(READ "${root}/${rel}" text)
    if(NOT text MATCHES "${any}")
      continue()
    endif()
    # one list element per line: protect the characters CMake lists treat specially first
    string(REPLACE "\\" "<bs>" text "${text}")
    string(REPLACE ";" "<sc>" text "${text}")
    string(REPLACE "[" "<lb>" text "${text}")
    string(REPLACE "]" "<rb>" text "${text}")
    string(REPLACE "\n" ";" lines "${text}")
    set(no 0)
    foreach(line IN LISTS lines)
      math(EXPR no "${no} + 1")
      if(NOT line MATCHES "${any}")
        continue()
      endif()
      string(REPLACE "<bs>" "\\" line "${line}")
      string(REPLACE "<sc>" ";" line "${line}")
      string(REPLACE "<lb>" "[" line "${line}")
      string(REPLACE "<rb>" "]" line "${line}")
      set(found "")
      foreach(n IN LISTS _pat_names)
        if(NOT line MATCHES "${_pat_${n}}")
          continue()
        endif()
        set(ok FALSE)
        foreach(k RANGE 1 ${_allow_n})
          if(_allow_file_${k} STREQUAL rel AND _allow_pat_${k} STREQUAL n AND line MATCHES "${_allow_re_${k}}")
            set(ok TRUE)
          endif()
        endforeach()
        if(NOT ok)
          string(APPEND keys "${rel}:${no}: ${n}\n")
          list(APPEND found ${n})
        endif()
      endforeach()
      if(found)
        string(STRIP "${line}" shown)
        list(JOIN found ", " found)
        string(APPEND hits "  ${rel}:${no}: (${found}) ${shown}\n")
        math(EXPR n_hits "${n_hits} + 1")
      endif()
    endforeach()
  endforeach()
  set(_hits "${hits}" PARENT_SCOPE)
  set(_keys "${keys}" PARENT_SCOPE)
  set(_n_hits ${n_hits} PARENT_SCOPE)
endfunction()

set(_dirs include core plugins ports tools tests docs cmake scripts .ci)
set(_top README.md CMakeLists.txt)

if(SELFTEST)
  set(w "${SELFTEST}")
  file(REMOVE_RECURSE "${w}")
  file(WRITE "${w}/core/a.c" "/* see DESIGN.md */\nint x; /* fine: LTC_DESIGN_X, designs */\n/* (DESIGN §3) */\n")
  file(WRITE "${w}/docs/b.md" "line one\n\nthe DESIGN 5 metric; [x] \\\n(issue 4) and ../shared/data\n")
  file(WRITE "${w}/.ci/steps/10-clone-alone.sh"
       "# a clone in a fresh folder with nothing beside it (no ../shared, no other checkout): what a\n"
       "echo ../shared\n")
  file(WRITE "${w}/tests/data/SOURCES.md" "DESIGN.md is fine here\n")
  _scan("${w}" core/a.c docs/b.md .ci/steps/10-clone-alone.sh tests/data/SOURCES.md)
  set(expect "core/a.c:1: design_file\ncore/a.c:1: design_word\ncore/a.c:3: design_word\ncore/a.c:3: section\n"
             "docs/b.md:3: design_word\ndocs/b.md:4: issue\ndocs/b.md:4: up_shared\ndocs/b.md:4: shared_data\n"
             ".ci/steps/10-clone-alone.sh:2: up_shared\n")
  string(CONCAT expect ${expect})
  if(NOT _keys STREQUAL expect)
    message(FATAL_ERROR "self-test: expected\n${expect}got\n${_hits}")
  endif()
  file(REMOVE_RECURSE "${w}")
  message(STATUS "self-test: every pattern found, the allowed line passed, tests/data skipped")
  return()
endif()

if(NOT SRC)
  message(FATAL_ERROR "usage: cmake -DSRC=<source dir> [-DGIT=<git>] -P check_no_outside_refs.cmake")
endif()
set(files "")
if(GIT AND EXISTS "${SRC}/.git")
  execute_process(COMMAND "${GIT}" -C "${SRC}" -c core.quotepath=off ls-files -- ${_dirs} ${_top}
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET)
  if(rc EQUAL 0)
    string(REPLACE "\n" ";" files "${out}")
  endif()
endif()
if(NOT files)
  foreach(dir IN LISTS _dirs)
    file(GLOB_RECURSE f RELATIVE "${SRC}" "${SRC}/${dir}/*")
    list(APPEND files ${f})
  endforeach()
  foreach(f IN LISTS _top)
    if(EXISTS "${SRC}/${f}")
      list(APPEND files "${f}")
    endif()
  endforeach()
endif()
list(LENGTH files n_files)
_scan("${SRC}" ${files})
if(_n_hits GREATER 0)
  message(NOTICE "${_hits}")
  message(FATAL_ERROR "${_n_hits} line(s) refer to files outside the repository or to tracker issues; the "
          "conventions are in docs/conventions.md: point to its sections instead")
endif()
message(STATUS "${n_files} files: no references outside the repository")
