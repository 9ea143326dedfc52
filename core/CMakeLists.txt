# ltcir_core: C99, libm only. No heap, no stdio, no threads, no mutable globals
# (tests/core/check_core_symbols.cmake proves it on the built archive).
add_library(ltcir_core STATIC
  status.c
  arena.c
  port.c
  version.c
  light.c
  light_fit.c
  texture.c
  render.c
  shade.c
  brdf.c
  simd/dispatch.c
  simd/kernels.c
)
ltc_add_simd_sources(ltcir_core kernels/vec3.c)

# ---- integration kernels: spherical polygons, clipped cosine, axial moments, LTC, gradation --------------
# target_sources(ltcir_core PRIVATE ...) / ltc_add_simd_sources(ltcir_core kernels/...)
target_sources(ltcir_core PRIVATE ltc.c integrate.c integrate_tangent.c)
ltc_add_simd_sources(ltcir_core kernels/integrate.c)

# ---- plugin interface and core data types: mesh, image, camera, plugin registry ----------------------------
# target_sources(ltcir_core PRIVATE ...)
target_sources(ltcir_core PRIVATE image.c mesh.c camera.c plugin.c)

# ---- GGX reference, classic LUT, LTC mapper MLP ------------------------------------------------------------
# target_sources(ltcir_core PRIVATE ...)
target_sources(ltcir_core PRIVATE ggx.c lut.c mlp.c mapper.c data/ltc_lut_data.c data/ltc_mlp_default.c
                                  data/ltc_principled_data.c)
ltc_add_simd_sources(ltcir_core kernels/mapper_mlp.c)

# ---- scene: BVH, watertight rays, G-buffer, visibility (include/ltcir/scene.h) ----------------------------
target_sources(ltcir_core PRIVATE bvh.c scene.c gbuffer.c visibility.c)

add_library(ltcir::core ALIAS ltcir_core)
set_target_properties(ltcir_core PROPERTIES EXPORT_NAME core OUTPUT_NAME ltcir_core)
target_include_directories(ltcir_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${LTC_CONFIG_INCLUDE_DIR}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(be IN LISTS LTC_SIMD_BACKENDS)
  string(TOUPPER "${be}" BE)
  target_compile_definitions(ltcir_core PRIVATE LTC_HAVE_${BE}=1)
endforeach()
ltc_strict(ltcir_core)
# Float code must not silently promote to double (single-precision FPUs): every double in core is explicit.
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ltcir_core PRIVATE -Wdouble-promotion)
endif()
# Core's double-precision paths are left out with LTC_CORE_DOUBLE=OFF, for targets whose FPU is
# single-precision: the image metrics, the inversion and the double GGX of include/ltcir/ggx.h (public API, in
# core). The double references and trainers (tests, benchmarks, the tools) are the library ltcir_ref (core/ref/).
# Sources and headers see the choice as LTC_CORE_DOUBLE from the generated ltcir/config.h (every core header
# includes it), not from a -D flag, so an installed consumer sees the same.
if(LTC_CORE_DOUBLE)
  target_sources(ltcir_core PRIVATE ref/ggx_ref.c metrics.c invert_plan.c invert_init.c invert_points.c invert_light.c
                                     invert_material.c invert_state.c invert_result.c invert_job.c invert_views.c
                                     invert_exposure.c)
endif()
# libm: a separate library on every GCC/Clang target (glibc, newlib); part of the C runtime with MSVC
if(NOT MSVC)
  target_link_libraries(ltcir_core PUBLIC m)
endif()
install(TARGETS ltcir_core EXPORT ltcirCoreTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# the double references and trainers: their own library, ltcir_ref (LTC_CORE_DOUBLE only)
add_subdirectory(ref)
