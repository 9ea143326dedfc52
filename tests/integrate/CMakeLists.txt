# tests of the integration kernels: LTC lobe, spherical polygons, clipped cosine, axial moments,
# gradation lights, batch kernels per SIMD back end.
# Bare-metal targets (qemu-system-arm, a few MiB of RAM) run the same cases on fewer random inputs.
set(_ltc_int_defs "")
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(_ltc_int_defs LTC_TEST_SMALL=1)
elseif(LTC_SANITIZE)
  set(_ltc_int_defs LTC_TEST_SANITIZED=1) # 10^5 instead of 10^6 SIMD agreement cases (instrumented code is slow)
endif()
ltc_add_test_cases(test_ltc AREA integrate SOURCES test_ltc.c
  CASES ltc_normalised ltc_params_lean ltc_lut_layout ltc_sample_pdf ltc_bad_input DEFS ${_ltc_int_defs})
if(LTC_CORE_DOUBLE)
  ltc_add_test_cases(test_integrate AREA integrate SOURCES test_integrate.c
    CASES simd_math primitives clip clipped_cosine tau11 ltc_const ltc_horizon ltc_gradation world_frame gradation_fit gradation_diffuse gradation_constant
          sphere_identities subdivision simd_agree simd_patterns bad_input batch_api LIBS ltcir_ref DEFS ${_ltc_int_defs})
endif()
# the probe, end to end (a host build with the tools and the double references)
if(TARGET ltcir AND LTC_CORE_DOUBLE AND NOT CMAKE_CROSSCOMPILING)
  ltc_add_test_cases(test_probe AREA integrate SOURCES test_probe.c CASES probe scale
    DEFS "LTC_TEST_LTCIR=\"$<TARGET_FILE:ltcir>\"")
  add_dependencies(test_probe ltcir)
endif()
