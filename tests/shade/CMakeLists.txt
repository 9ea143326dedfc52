# Shading points under gradation light meshes (core/shade.c).
if(LTC_HAVE_PTHREAD_PORT)
  ltc_add_test_cases(test_shade AREA shade SOURCES test_shade.c
    CASES constant_env vs_monte_carlo batch sizes bad_input
    LIBS ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
else()
  ltc_add_test_cases(test_shade AREA shade SOURCES test_shade.c
    CASES constant_env vs_monte_carlo batch sizes bad_input LIBS ltcir_port_serial)
endif()
