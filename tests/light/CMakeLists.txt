# Lights: the indexed form with shared vertices and the triangle soup (core/light.c).
ltc_add_test_cases(test_light AREA light SOURCES test_light.c
  CASES icosphere locator locator_thin matches_soup basis validate sizes)
# Fitting lights to equirectangular maps, refinement, export (core/light_fit.c). The real-map case reads an EXR
# when the plugins are built; the worker-count case runs the pthread port where there is one.
set(_fit_libs ltcir_port_serial)
set(_fit_defs "")
if(LTC_HAVE_PTHREAD_PORT)
  list(APPEND _fit_libs ltcir_port_pthread)
  list(APPEND _fit_defs LTC_TEST_HAVE_PTHREAD=1)
endif()
if(LTC_BUILD_PLUGINS AND TARGET ltcir_plugin_exr)
  enable_language(CXX) # the plugin's imported dependencies carry C++ compile features
  list(APPEND _fit_libs ltcir_plugin_exr)
  list(APPEND _fit_defs LTC_TEST_HAVE_EXR=1)
endif()
set(_fit_cases from_map recover nonnegative error_falls_level error_falls_budget refine_conforming edges_polygon
  edges_properties edges_real_maps workers sizes bad_input)
if(LTC_CORE_DOUBLE)
  list(APPEND _fit_cases env_reference) # core/ref/env_ref.c, the references of ltcir light-fit
  list(APPEND _fit_libs ltcir_ref)
endif()
ltc_add_test_cases(test_light_fit AREA light_fit SOURCES test_light_fit.c CASES ${_fit_cases}
  LIBS ${_fit_libs} DEFS ${_fit_defs})
# `ltcir light-fit` end to end on a real map: a fit, its rendered error, the light written as EXR.
set(_fit_env "${LTC_TEST_DATA}/blender/sphere_tiles/env_train.exr")
if(TARGET ltcir AND LTC_BUILD_PLUGINS AND LTC_CORE_DOUBLE)
  add_test(NAME tools.light_fit COMMAND ltcir light-fit --env "${_fit_env}" --budget 320 --normals 64 --samples 64
           --out "${CMAKE_CURRENT_BINARY_DIR}/light_fit.exr")
  set_tests_properties(tools.light_fit PROPERTIES LABELS tools TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "wrote .*light_fit.exr.*\\| edges 320 \\| affine \\| 320 \\| [1-9]")
endif()
# The procedural sharp-ring map (docs/light.md, "The maps"): its rings' edges found (edge runs > 0).
if(TARGET ltcir AND LTC_BUILD_PLUGINS AND LTC_CORE_DOUBLE)
  add_test(NAME tools.light_fit_synthetic COMMAND ltcir light-fit --synthetic sharp-ring --size 256 --budget 1280
           --normals 0)
  set_tests_properties(tools.light_fit_synthetic PROPERTIES LABELS tools TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "map sharp-ring: 256x128.*\\| edges 1280 \\| affine \\| 1280 \\| [1-9]")
endif()
