# Frames: G-buffer, visibility, LTC shading and compositing (core/render.c).
# Not on bare-metal targets: a frame needs megabytes.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  return()
endif()
set(_cases exact_size composite workers convex_shadows tiled_sphere vertex_material bad_input)
if(LTC_HAVE_PTHREAD_PORT)
  ltc_add_test_cases(test_render AREA render SOURCES test_render.c CASES ${_cases}
    LIBS ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
else()
  ltc_add_test_cases(test_render AREA render SOURCES test_render.c CASES ${_cases} LIBS ltcir_port_serial)
endif()
