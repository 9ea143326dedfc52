# cmake -DNM=<nm> -DLIB=<archive> -DEXPECT=clean|violations [-DCHECK_GLOBALS=ON] [-DFORBID_SOFT_DOUBLE=ON]
#       -P check_core_symbols.cmake
# Fails (EXPECT=clean) if the archive needs heap, stdio, exit/abort or thread symbols, or defines writable
# data (mutable globals or function statics). With FORBID_SOFT_DOUBLE (a single-precision Arm target, core
# built with LTC_CORE_DOUBLE=OFF) it also fails on any double-precision arithmetic: the EABI's software
# double routines or double libm functions; only float<->double conversions (variadic arguments) are allowed.
# With EXPECT=violations it passes only if it finds each kind.
if(NOT NM OR NOT LIB)
  message(FATAL_ERROR "usage: -DNM=<nm> -DLIB=<archive> -DEXPECT=clean|violations")
endif()
execute_process(COMMAND ${NM} ${LIB} OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${LIB} failed: ${err}")
endif()
set(forbidden_undef
  "malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|strdup|strndup"
  "|printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|__printf_chk|__fprintf_chk|__sprintf_chk|__snprintf_chk|__vsnprintf_chk"
  "|puts|fputs|putchar|fputc|putc|fwrite|fread|fopen|fclose|fflush|fseek|ftell|fgets|getc|fgetc|perror|scanf|sscanf|fscanf"
  "|stdout|stderr|stdin|_IO_putc|_IO_getc"
  "|exit|_exit|abort|atexit|__assert_fail|assert"
  "|pthread_[A-Za-z_]+|thrd_[a-z_]+|mtx_[a-z_]+|cnd_[a-z_]+|sem_[a-z_]+|__cxa_[a-z_]+")
if(FORBID_SOFT_DOUBLE)
  list(APPEND forbidden_undef
    "|__aeabi_d(add|sub|rsub|mul|div|cmp[a-z]*|2iz|2uiz|2lz|2ulz|neg)|__aeabi_(i|ui|l|ul)2d"
    "|sqrt|cbrt|sin|cos|tan|asin|acos|atan|atan2|exp|exp2|expm1|log|log2|log10|log1p|pow|floor|ceil|fmod|modf"
    "|round|trunc|fabs|hypot|ldexp|frexp")
endif()
string(REPLACE ";" "" forbidden_undef "${forbidden_undef}")
string(REPLACE "\n" ";" lines "${out}")
set(undef_hits "")
set(data_hits "")
foreach(line IN LISTS lines)
  if(line MATCHES "^[ \t]*U[ \t]+([A-Za-z0-9_.@]+)$")
    set(sym "${CMAKE_MATCH_1}")
    string(REGEX REPLACE "@.*$" "" sym "${sym}")
    if(sym MATCHES "^(${forbidden_undef})$")
      list(APPEND undef_hits "${sym}")
    endif()
  elseif(CHECK_GLOBALS AND line MATCHES "^[0-9a-fA-F]+[ \t]+([BbDdCGgSs])[ \t]+([A-Za-z0-9_.$@]+)$")
    list(APPEND data_hits "${CMAKE_MATCH_2} (${CMAKE_MATCH_1})")
  elseif(CHECK_GLOBALS AND line MATCHES "^[ \t]*C[ \t]+([A-Za-z0-9_.$@]+)$")
    list(APPEND data_hits "${CMAKE_MATCH_1} (common)")
  endif()
endforeach()
list(REMOVE_DUPLICATES undef_hits)
list(REMOVE_DUPLICATES data_hits)
if(EXPECT STREQUAL "violations")
  set(missing "")
  if(NOT undef_hits MATCHES "malloc")
    list(APPEND missing "malloc")
  endif()
  if(NOT undef_hits MATCHES "printf|puts")
    list(APPEND missing "stdio")
  endif()
  if(NOT undef_hits MATCHES "pthread_")
    list(APPEND missing "pthread")
  endif()
  if(NOT data_hits MATCHES "impure_counter" OR NOT data_hits MATCHES "impure_calls")
    list(APPEND missing "mutable globals")
  endif()
  if(FORBID_SOFT_DOUBLE AND NOT undef_hits MATCHES "__aeabi_d")
    list(APPEND missing "double arithmetic")
  endif()
  if(missing)
    message(FATAL_ERROR "the purity check missed: ${missing} (found: ${undef_hits} ${data_hits})")
  endif()
  message(STATUS "purity check flags the impure fixture: ${undef_hits}; ${data_hits}")
else()
  if(undef_hits OR data_hits)
    message(FATAL_ERROR "core is not pure:\n  forbidden symbols needed: ${undef_hits}\n  writable data defined: ${data_hits}")
  endif()
  set(_extra "")
  if(FORBID_SOFT_DOUBLE)
    set(_extra ", no double arithmetic")
  endif()
  message(STATUS "core is pure: no heap, stdio, exit/abort, thread symbols or writable data${_extra} in ${LIB}")
endif()
