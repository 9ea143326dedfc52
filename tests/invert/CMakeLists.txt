# Inverse rendering (core/invert_*.c) on a procedural scene the LTC renderer photographs.
# Not on bare-metal targets (a problem needs tens of megabytes) nor without LTC_CORE_DOUBLE (the solver is
# double precision).
if(CMAKE_SYSTEM_NAME STREQUAL "Generic" OR NOT LTC_CORE_DOUBLE)
  return()
endif()
set(_cases recovers job robust_input gradient roughness_model workers resume vertex_domain bad_input confidence priors choice
           source_views budget packing masks_clip exposure)
if(LTC_HAVE_PTHREAD_PORT)
  ltc_add_test_cases(test_invert AREA invert SOURCES test_invert.c CASES ${_cases}
    LIBS ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
else()
  ltc_add_test_cases(test_invert AREA invert SOURCES test_invert.c CASES ${_cases} LIBS ltcir_port_serial)
endif()
