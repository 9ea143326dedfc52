# ltcir tests. Each test executable holds named cases; every case is its own CTest test
# (ctest -N lists them as <area>.<case>). The input files the tests read are in tests/data (what each one is
# for, where it comes from and its licence: tests/data/SOURCES.md); LTC_TEST_DATA points them elsewhere.
set(LTC_TEST_DATA "${PROJECT_SOURCE_DIR}/tests/data" CACHE PATH "folder of the tests' input files (read-only)")

# ---- label `target`: the cases that need the target. CI runs only these under emulation (qemu-aarch64,
# qemu-system-arm, qemu-s390x: `ctest -L target`); every case still runs natively and under the sanitizers. A case is
# here when its result depends on the target -- the SIMD back end (NEON against scalar), byte order (s390x: the
# weights file), float evaluation and libm (s390x's FLT_EVAL_METHOD, newlib's libm), 32-bit types (Cortex-M: exact
# sizes, overflow checks), the purity of the target's archive -- or when it is a unit test that takes a second or so
# under emulation. Not here: what tests the double-precision references themselves (the Monte Carlo renderer, the
# mapper's lobe metric: its regression guard, training), brute-force comparisons, worker-count determinism and the
# inversion, which compute the same on every target and took minutes under qemu (docs/constrained.md, "Targets CI
# builds and tests"). `area.*` is every case of an area.
set(LTC_TARGET_TESTS
  arena.* status.* core_types.* image.* texture.* simd.* ports.* integrate.* metrics.scaled_and_mask metrics.bad_input
  mapper.ggx_normalisation mapper.ggx_reciprocity mapper.ggx_float_double mapper.lobe_pdf_fused mapper.lobe_grad
  mapper.mlp_backward mapper.mapper_derivatives mapper.simd_batch mapper.mlp_symmetry mapper.weights_file
  mapper.weights_decoding
  light.icosphere light.matches_soup light.basis light.validate light.sizes
  light_fit.from_map light_fit.recover light_fit.nonnegative light_fit.error_falls_level light_fit.sizes
  light_fit.bad_input light_fit.env_reference
  shade.constant_env shade.visibility shade.batch shade.sizes shade.bad_input shade.moments_tangent_rules
  shade.rgb_gradient shade.droughness_bad_input shade.lobe_tangent shade.moments_tangent
  scene.ray_triangle scene.watertight scene.gbuffer_quad scene.vertex_material scene.normal_map scene.sampling
  scene.sizes scene.bad_input
  render.tiled_sphere render.bad_input ref.mis_weights)

# ltc_add_test_cases(<exe> AREA <area> SOURCES <src>... CASES <case>... [LIBS <lib>...] [DEFS <def>...])
function(ltc_add_test_cases exe)
  cmake_parse_arguments(T "" "AREA" "SOURCES;CASES;LIBS;DEFS" ${ARGN})
  add_executable(${exe} ${T_SOURCES} ${LTC_BAREMETAL_STARTUP})
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/core)
  target_link_libraries(${exe} PRIVATE ltcir_core ${T_LIBS})
  target_compile_definitions(${exe} PRIVATE ${T_DEFS} "LTC_TEST_DATA_DIR=\"${LTC_TEST_DATA}\"")
  ltc_strict(${exe})
  foreach(c IN LISTS T_CASES)
    add_test(NAME ${T_AREA}.${c} COMMAND ${exe} ${c})
    # emulated targets (qemu-user, qemu-system-arm) run the double-precision references in software
    if(CMAKE_CROSSCOMPILING)
      set(_ltc_timeout 1500)
    else()
      set(_ltc_timeout 300)
    endif()
    set_tests_properties(${T_AREA}.${c} PROPERTIES LABELS "${T_AREA}" TIMEOUT ${_ltc_timeout})
    if("${T_AREA}.*" IN_LIST LTC_TARGET_TESTS OR "${T_AREA}.${c}" IN_LIST LTC_TARGET_TESTS)
      set_property(TEST ${T_AREA}.${c} APPEND PROPERTY LABELS target)
    endif()
  endforeach()
endfunction()

list(LENGTH LTC_SIMD_BACKENDS _ltc_n_backends)
ltc_add_test_cases(test_arena AREA arena SOURCES core/test_arena.c
  CASES alignment exhaustion rewind high_water exact_size)
ltc_add_test_cases(test_status AREA status SOURCES core/test_status.c
  CASES strings error_detail format version
  DEFS "LTC_TEST_PROJECT_VERSION=\"${PROJECT_VERSION}\"")
ltc_add_test_cases(test_core_types AREA core_types SOURCES core/test_core_types.c CASES mesh vertex_material uv_sphere tiles camera look_at registry)
ltc_add_test_cases(test_camera AREA core_types SOURCES core/test_camera.c
  CASES undistort_roundtrip ray_vs_project pinhole_unchanged radial_closed_form sees_box)
ltc_add_test_cases(test_image AREA image SOURCES core/test_image.c CASES alloc_validate pixel_sampling stats_srgb preview_blit)
ltc_add_test_cases(test_texture AREA texture SOURCES core/test_texture.c
  CASES equirect_mapping equirect_radiance equirect_lookup texture_sample)
if(LTC_CORE_DOUBLE)
  ltc_add_test_cases(test_metrics AREA metrics SOURCES core/test_metrics.c CASES psnr_ssim scaled_and_mask bad_input orb)
endif()
ltc_add_test_cases(test_simd AREA simd SOURCES core/test_simd.c
  CASES backends normalize3 DEFS LTC_TEST_SIMD_BACKENDS=${_ltc_n_backends})

if(LTC_HAVE_PTHREAD_PORT)
  ltc_add_test_cases(test_ports AREA ports SOURCES ports/test_ports.c
    CASES serial_order validate partition pthread_tasks determinism pthread_errors
    LIBS ltcir_port_serial ltcir_port_pthread DEFS LTC_TEST_HAVE_PTHREAD=1)
else()
  ltc_add_test_cases(test_ports AREA ports SOURCES ports/test_ports.c
    CASES serial_order validate partition determinism LIBS ltcir_port_serial)
endif()

# Areas with their own CMakeLists.txt (integration kernels, mapper, plugins, fuzz replay, ...).
foreach(area integrate mapper plugins fuzz light shade ref scene render invert targets tools)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()

# ---- every public header compiles on its own (twice: include guards) and the umbrella includes them all --
# (the generated ltcir/config.h among them)
file(GLOB _ltc_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/ltcir/*.h")
list(APPEND _ltc_headers "${LTC_CONFIG_INCLUDE_DIR}/ltcir/config.h")
set(_ltc_header_tus "")
foreach(h IN LISTS _ltc_headers)
  get_filename_component(hn "${h}" NAME_WE)
  set(tu "${CMAKE_CURRENT_BINARY_DIR}/headers/${hn}.c")
  file(CONFIGURE OUTPUT "${tu}" CONTENT "#include \"ltcir/${hn}.h\"\n#include \"ltcir/${hn}.h\"\nint ltc_header_${hn}_ok;\n")
  list(APPEND _ltc_header_tus "${tu}")
endforeach()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/headers/all.c" CONTENT
  "#include \"ltcir/ltcir.h\"\n#include \"ltcir/port_serial.h\"\n#include \"ltcir/port_pthread.h\"\nint ltc_header_all_ok;\n")
add_library(ltc_header_check STATIC ${_ltc_header_tus} "${CMAKE_CURRENT_BINARY_DIR}/headers/all.c")
target_include_directories(ltc_header_check PRIVATE ${PROJECT_SOURCE_DIR}/include ${LTC_CONFIG_INCLUDE_DIR})
ltc_strict(ltc_header_check)
# the same for the plugins' headers (C ABIs: compiled as C), when the plugins are built
if(LTC_BUILD_PLUGINS)
  file(GLOB _ltc_plugin_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/plugins/include/ltcir/*.h")
  set(_ltc_plugin_header_tus "")
  foreach(h IN LISTS _ltc_plugin_headers)
    get_filename_component(hn "${h}" NAME_WE)
    set(tu "${CMAKE_CURRENT_BINARY_DIR}/headers/plugins/${hn}.c")
    file(CONFIGURE OUTPUT "${tu}" CONTENT "#include \"ltcir/${hn}.h\"\n#include \"ltcir/${hn}.h\"\nint ltc_header_${hn}_ok;\n")
    list(APPEND _ltc_plugin_header_tus "${tu}")
  endforeach()
  add_library(ltc_plugin_header_check STATIC ${_ltc_plugin_header_tus})
  set_target_properties(ltc_plugin_header_check PROPERTIES LINKER_LANGUAGE C)
  target_include_directories(ltc_plugin_header_check PRIVATE ${PROJECT_SOURCE_DIR}/include
                             ${LTC_CONFIG_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/plugins/include)
  ltc_strict(ltc_plugin_header_check)
endif()

# ---- core purity: no heap, no stdio, no threads, no mutable globals in libltcir_core.a -------------
# A deliberately impure archive proves the check catches each kind of violation.
add_library(ltc_symcheck_bad STATIC core/fixtures/impure.c)
set(_ltc_check_globals ON)
if(LTC_SANITIZE)
  set(_ltc_check_globals OFF) # sanitizer instrumentation adds its own data symbols
endif()
# On a single-precision FPU with core's double paths left out, core must not do any double arithmetic.
set(_ltc_no_double OFF)
if(NOT LTC_CORE_DOUBLE AND LTC_CORTEX_M STREQUAL "m4f")
  set(_ltc_no_double ON)
endif()
add_test(NAME purity.core_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:ltcir_core> -DEXPECT=clean
          -DCHECK_GLOBALS=${_ltc_check_globals} -DFORBID_SOFT_DOUBLE=${_ltc_no_double}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_core_symbols.cmake)
add_test(NAME purity.detects_violations
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:ltc_symcheck_bad> -DEXPECT=violations
          -DCHECK_GLOBALS=ON -DFORBID_SOFT_DOUBLE=${_ltc_no_double}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_core_symbols.cmake)
set_tests_properties(purity.core_symbols purity.detects_violations PROPERTIES LABELS "purity;target")
# The double references and trainers are their own library (ltcir_ref, core/ref/): core code all the same, and
# none of it in libltcir_core.a.
add_test(NAME purity.core_no_ref
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:ltcir_core> -DEXPECT=none
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_no_ref_symbols.cmake)
set_tests_properties(purity.core_no_ref PROPERTIES LABELS "purity;target")
if(TARGET ltcir_ref)
  add_test(NAME purity.ref_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:ltcir_ref> -DEXPECT=clean
            -DCHECK_GLOBALS=${_ltc_check_globals} -DFORBID_SOFT_DOUBLE=OFF
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_core_symbols.cmake)
  add_test(NAME purity.no_ref_detects
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:ltcir_ref> -DEXPECT=some
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_no_ref_symbols.cmake)
  set_tests_properties(purity.ref_symbols purity.no_ref_detects PROPERTIES LABELS "purity;target")
endif()

# ---- the README's C example is the file the consumer tests compile (examples/readme.c) -------------------------------------
add_test(NAME install.readme_example_matches
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
          -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/readme.c
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_readme_example.cmake)
set_tests_properties(install.readme_example_matches PROPERTIES LABELS install)

# ---- the sources and docs stand alone: no pointers to files outside the repository or to tracker issues --
# (the conventions they rely on are docs/conventions.md); the self-test proves the scan finds each pattern.
find_package(Git QUIET)
add_test(NAME docs.no_outside_refs
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DGIT=${GIT_EXECUTABLE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_no_outside_refs.cmake)
add_test(NAME docs.no_outside_refs_detects
  COMMAND ${CMAKE_COMMAND} -DSELFTEST=${CMAKE_CURRENT_BINARY_DIR}/no-outside-refs-selftest
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_no_outside_refs.cmake)
set_tests_properties(docs.no_outside_refs docs.no_outside_refs_detects PROPERTIES LABELS docs)

# ---- the installed package, used from a separate project (CMake and pkg-config) ---------------------
if(NOT CMAKE_CROSSCOMPILING AND NOT LTC_SANITIZE)
  find_program(LTC_BASH bash)
  if(LTC_BASH)
    add_test(NAME install.consumer
      COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/consumer-work ${CMAKE_C_COMPILER} ${CMAKE_COMMAND})
    set_tests_properties(install.consumer PROPERTIES LABELS install TIMEOUT 600)
  endif()
endif()
