# Compiler flags shared by every ltcir target.
#   ltc_strict(<target>)  -- C99, -Wall -Wextra -pedantic (-Werror with LTC_WERROR), for GCC and Clang.
function(ltc_strict target)
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE
      $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -pedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes>
      $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>)
    if(LTC_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()
