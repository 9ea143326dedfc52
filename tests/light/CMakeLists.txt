# Lights: the indexed form with shared vertices and the triangle soup (core/light.c).
ltc_add_test_cases(test_light AREA light SOURCES test_light.c
  CASES icosphere locator matches_soup basis validate sizes)
