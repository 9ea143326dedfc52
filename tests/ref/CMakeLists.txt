# The Monte Carlo reference renderer (core/ref/render_ref.c): double precision, so only with LTC_CORE_DOUBLE.
# Not on bare-metal targets: the Monte Carlo cases hold megabytes of static buffers.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  return()
endif()
if(LTC_CORE_DOUBLE)
  set(_cases mis_weights sph_triangle mesh_source constant_light vs_ltc equirect_source equirect_diffuse
             stderr_scaling occlusion determinism vertex_material_frame bounce bad_input)
  if(LTC_HAVE_PTHREAD_PORT)
    ltc_add_test_cases(test_render_ref AREA ref SOURCES test_render_ref.c CASES ${_cases}
      LIBS ltcir_ref ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
  else()
    ltc_add_test_cases(test_render_ref AREA ref SOURCES test_render_ref.c CASES ${_cases} LIBS ltcir_ref ltcir_port_serial)
  endif()
endif()
