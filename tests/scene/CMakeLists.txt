# The scene module (core/bvh.c, scene.c, gbuffer.c, visibility.c): procedural meshes here, the Blender datasets
# (through the plugins) in test_scene_data.
set(_cases bvh_brute ray_triangle watertight gbuffer_quad vertex_material normal_map sampling visibility_brute visibility_convex
           visibility_methods visibility_hits
           determinism sizes bad_input)
if(LTC_HAVE_PTHREAD_PORT)
  ltc_add_test_cases(test_scene AREA scene SOURCES test_scene.c CASES ${_cases}
    LIBS ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
else()
  ltc_add_test_cases(test_scene AREA scene SOURCES test_scene.c CASES ${_cases} LIBS ltcir_port_serial)
endif()

if(LTC_BUILD_PLUGINS)
  enable_language(CXX) # the plugins' imported dependencies carry C++ compile features
  set(_data_cases bvh_meshes coverage_datasets palette vertex_palette sphere_visible suzanne_occluded methods_datasets
                  determinism_suzanne)
  if(LTC_HAVE_PTHREAD_PORT)
    ltc_add_test_cases(test_scene_data AREA scene SOURCES test_scene_data.c CASES ${_data_cases}
      LIBS ltcir_plugin_all ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
  else()
    ltc_add_test_cases(test_scene_data AREA scene SOURCES test_scene_data.c CASES ${_data_cases}
      LIBS ltcir_plugin_all ltcir_port_serial)
  endif()
endif()
