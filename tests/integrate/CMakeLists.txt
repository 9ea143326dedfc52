# tests of the integration kernels (issue 3): LTC lobe, spherical polygons, clipped cosine, axial moments,
# gradation lights, batch kernels per SIMD back end.
ltc_add_test_cases(test_ltc AREA integrate SOURCES test_ltc.c
  CASES ltc_normalised ltc_params_lean ltc_lut_layout ltc_sample_pdf ltc_bad_input)
