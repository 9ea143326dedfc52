# ltcir_core: C99, libm only. No heap, no stdio, no threads, no mutable globals
# (tests/core/check_core_symbols.cmake proves it on the built archive).
add_library(ltcir_core STATIC
  status.c
  arena.c
  port.c
  version.c
  simd/dispatch.c
  simd/kernels.c
)
ltc_add_simd_sources(ltcir_core kernels/vec3.c)
add_library(ltcir::core ALIAS ltcir_core)
set_target_properties(ltcir_core PROPERTIES EXPORT_NAME core OUTPUT_NAME ltcir_core)
target_include_directories(ltcir_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(be IN LISTS LTC_SIMD_BACKENDS)
  string(TOUPPER "${be}" BE)
  target_compile_definitions(ltcir_core PRIVATE LTC_HAVE_${BE}=1)
endforeach()
ltc_strict(ltcir_core)
find_library(LTC_LIBM m)
if(LTC_LIBM)
  target_link_libraries(ltcir_core PUBLIC m)
endif()
install(TARGETS ltcir_core EXPORT ltcirTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
