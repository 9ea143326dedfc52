# ltcir_ref: the double-precision references and trainers (Monte Carlo renderers, the environment references of
# light fitting, the LUT fitter, the MLP trainer), for the tests, the benchmarks and the tools. Not installed:
# libltcir_core.a holds what a renderer links and nothing else (test purity.core_no_ref). Core code all the
# same: C99, libm, no heap, no stdio, no threads, no mutable globals (test purity.ref_symbols). Headers
# core/ref/*.h (private: the users add core/ to their include path). Absent with LTC_CORE_DOUBLE=OFF.
# ggx_ref.c (the public double GGX of include/ltcir/ggx.h) is part of ltcir_core.
if(NOT LTC_CORE_DOUBLE)
  return()
endif()
add_library(ltcir_ref STATIC
  env_ref.c
  fit_ref.c
  fit_principled_ref.c
  integrate_ref.c
  render_ref.c
  render_frame_ref.c
  train_ref.c
)
add_library(ltcir::ref ALIAS ltcir_ref)
target_include_directories(ltcir_ref PUBLIC ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(ltcir_ref PUBLIC ltcir_core)
ltc_strict(ltcir_ref)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ltcir_ref PRIVATE -Wdouble-promotion)
endif()
