# tests of the GGX reference, the classic LUT and the LTC mapper MLP. The cases on core's double paths (the
# double GGX, core/ref/ through ltcir_ref) need LTC_CORE_DOUBLE; the rest run in the float-only build too.
set(_ltc_map_float_cases lobes_integrate simd_batch mlp_symmetry weights_file weights_decoding)
if(LTC_CORE_DOUBLE)
  set(_ltc_map_libs ltcir_port_serial ltcir_ref)
  ltc_add_test_cases(test_mapper AREA mapper SOURCES test_mapper.c
    CASES ggx_normalisation ggx_reciprocity ggx_albedo ggx_float_double ggx_sampling
          lobe_pdf_fused lobe_grad mlp_backward mapper_derivatives ${_ltc_map_float_cases} metric_gn metric_variants
          training_short train_determinism regression_guard
    LIBS ${_ltc_map_libs}
    DEFS "LTC_TEST_DOCS=\"${PROJECT_SOURCE_DIR}/docs/mapper.md\"")
else()
  ltc_add_test_cases(test_mapper AREA mapper SOURCES test_mapper.c CASES ${_ltc_map_float_cases})
endif()
