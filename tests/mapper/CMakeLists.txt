# tests of the GGX reference, the classic LUT and the LTC mapper MLP
if(LTC_CORE_DOUBLE)
  set(_ltc_map_libs ltcir_port_serial ltcir_ref)
  ltc_add_test_cases(test_mapper AREA mapper SOURCES test_mapper.c
    CASES ggx_normalisation ggx_reciprocity ggx_albedo ggx_float_double ggx_sampling
          lobe_pdf_fused lobe_grad mlp_backward mapper_derivatives lobes_integrate simd_batch mlp_symmetry metric_gn
          weights_file weights_decoding training_short train_determinism regression_guard
    LIBS ${_ltc_map_libs}
    DEFS "LTC_TEST_DOCS=\"${PROJECT_SOURCE_DIR}/docs/mapper.md\"")
endif()
