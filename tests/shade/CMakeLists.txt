# Shading points under gradation light meshes (core/shade.c).
set(_cases constant_env visibility batch sizes bad_input)
if(LTC_CORE_DOUBLE)
  list(APPEND _cases vs_monte_carlo) # the Monte Carlo reference uses core's double GGX
  set(_shade_libs ltcir_ref)
else()
  set(_shade_libs "")
endif()
if(LTC_HAVE_PTHREAD_PORT)
  ltc_add_test_cases(test_shade AREA shade SOURCES test_shade.c CASES ${_cases}
    LIBS ${_shade_libs} ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
else()
  ltc_add_test_cases(test_shade AREA shade SOURCES test_shade.c CASES ${_cases} LIBS ${_shade_libs} ltcir_port_serial)
endif()
