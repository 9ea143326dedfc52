# Shading points under gradation light meshes (core/shade.c).
set(_cases constant_env visibility batch sizes bad_input)
if(LTC_CORE_DOUBLE)
  list(APPEND _cases vs_monte_carlo vs_monte_carlo_principled) # the Monte Carlo reference uses core's double GGX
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

# Derivatives with respect to the material (core/integrate_tangent.c, ltc_shade_point_droughness). The cases
# against the double closed forms need core/ref (LTC_CORE_DOUBLE); bare-metal targets run fewer random cases
# and leave out the shading differences (about 2000 shaded points; 11 s under qemu-system-arm, where it passes).
set(_grad_cases moments_tangent_rules rgb_gradient droughness_bad_input)
set(_grad_defs "")
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(_grad_defs LTC_TEST_SMALL=1)
else()
  list(APPEND _grad_cases shade_droughness)
endif()
if(LTC_CORE_DOUBLE)
  list(APPEND _grad_cases lobe_tangent moments_tangent)
endif()
ltc_add_test_cases(test_shade_gradient AREA shade SOURCES test_shade_gradient.c CASES ${_grad_cases}
  LIBS ${_shade_libs} DEFS ${_grad_defs})

# The surface models in double (ltcir/brdf.h; core's double paths).
if(LTC_CORE_DOUBLE)
  ltc_add_test_cases(test_brdf AREA shade SOURCES test_brdf.c CASES model_names reciprocity values principled_fresnel)
endif()
