# Fuzz harnesses (tests/fuzz/fuzz_<loader>.c). Each is built as a standalone replay driver (always, with the
# tests) that CTest runs over the seed corpora (files of tests/data and tests/fuzz/corpus/<loader>/) and over
# every crash reproducer committed under tests/fuzz/crashes/<loader>/; with LTC_BUILD_FUZZERS=ON (clang) each
# is also a libFuzzer binary fuzz_<loader> (see docs/plugins.md for how to run them).
if(NOT LTC_BUILD_PLUGINS)
  return()
endif()
enable_language(CXX) # the plugins' imported dependencies carry C++ compile features
set(_d "${LTC_TEST_DATA}")
set(_c "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
set(_x "${CMAKE_CURRENT_SOURCE_DIR}/crashes")
set(LTC_FUZZ_exr_LIBS ltcir_plugin_exr)
set(LTC_FUZZ_exr_SEEDS "${_d}/exr" "${_d}/blender/sphere_tiles/test/r_000.exr" "${_d}/blender/sphere_tiles/env_train.exr")
set(LTC_FUZZ_png_LIBS ltcir_plugin_png)
set(LTC_FUZZ_png_SEEDS "${_d}/gltf" "${_d}/gltf-regression" "${_d}/blender/sphere_tiles/gt_basecolor.png")
set(LTC_FUZZ_LOADERS exr png)
# plugins: later loaders append to LTC_FUZZ_LOADERS below
if(TARGET ltcir_plugin_draco)
  set(LTC_FUZZ_draco_LIBS ltcir_plugin_draco)
  set(LTC_FUZZ_draco_SEEDS "${_d}/drc" "${_d}/gltf/Box/glTF-Draco/0.bin" "${_d}/gltf/BoxMeta/glTF-Draco/buffer0.bin"
                           "${_d}/gltf/DracoSparseMesh/glTF-Draco/DracoSparseMesh.bin")
  list(APPEND LTC_FUZZ_LOADERS draco)
endif()
if(TARGET ltcir_plugin_gltf)
  set(LTC_FUZZ_gltf_LIBS ltcir_plugin_gltf)
  set(LTC_FUZZ_gltf_SEEDS "${_d}/gltf" "${_d}/gltf-regression" "${_d}/blender/sphere_tiles/gt.glb"
                          "${_d}/blender/suzanne_tiles/mesh.glb")
  list(APPEND LTC_FUZZ_LOADERS gltf)
endif()
if(TARGET ltcir_plugin_nerf)
  set(LTC_FUZZ_nerf_LIBS ltcir_plugin_nerf ltcir_plugin_jpeg ltcir_plugin_png)
  set(LTC_FUZZ_nerf_SEEDS "${_d}/blender/sphere_tiles/transforms_train.json" "${_d}/colmap/sphere_tiles/transforms_jpeg.json"
                          "${_d}/blender/suzanne_tiles/transforms_test.json" "${_d}/blender/sphere_tiles/gt.json")
  list(APPEND LTC_FUZZ_LOADERS nerf)
endif()

if(TARGET ltcir_plugin_jpeg)
  set(LTC_FUZZ_jpeg_LIBS ltcir_plugin_jpeg)
  set(LTC_FUZZ_jpeg_SEEDS "${_d}/colmap/sphere_tiles/images")
  list(APPEND LTC_FUZZ_LOADERS jpeg)
endif()
if(TARGET ltcir_plugin_colmap)
  set(LTC_FUZZ_colmap_LIBS ltcir_plugin_colmap ltcir_plugin_jpeg ltcir_plugin_png)
  set(LTC_FUZZ_colmap_SEEDS) # tests/fuzz/corpus/colmap/ (make_colmap_seeds.sh)
  list(APPEND LTC_FUZZ_LOADERS colmap)
endif()
if(TARGET ltcir_plugin_ply)
  set(LTC_FUZZ_ply_LIBS ltcir_plugin_ply)
  set(LTC_FUZZ_ply_SEEDS) # tests/fuzz/corpus/ply/
  list(APPEND LTC_FUZZ_LOADERS ply)
endif()
if(TARGET ltcir_plugin_obj)
  set(LTC_FUZZ_obj_LIBS ltcir_plugin_obj ltcir_plugin_png)
  set(LTC_FUZZ_obj_SEEDS) # tests/fuzz/corpus/obj/
  list(APPEND LTC_FUZZ_LOADERS obj)
endif()

foreach(l IN LISTS LTC_FUZZ_LOADERS)
  add_executable(replay_${l} fuzz_${l}.c replay_main.c)
  target_link_libraries(replay_${l} PRIVATE ${LTC_FUZZ_${l}_LIBS})
  target_include_directories(replay_${l} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  ltc_strict(replay_${l})
  set(_seeds ${LTC_FUZZ_${l}_SEEDS}) # every one must be there: the replay fails on a missing one
  if(EXISTS "${_c}/${l}")
    list(APPEND _seeds "${_c}/${l}")
  endif()
  add_test(NAME fuzz.replay_${l}_seeds COMMAND replay_${l} ${_seeds})
  add_test(NAME fuzz.replay_${l}_crashes COMMAND replay_${l} "${_x}/${l}")
  set_tests_properties(fuzz.replay_${l}_seeds fuzz.replay_${l}_crashes PROPERTIES LABELS fuzz TIMEOUT 300)
  # inputs that are slow (10 s each in a release build, 30 s under ASan) in a third-party decoder but must
  # still fail cleanly (docs/plugins.md); replayed when configured with -DLTC_TEST_SLOW=ON or LTC_TEST_SLOW
  # in the environment, and by .ci/steps/20-plugins.sh
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/slow/${l}" AND (LTC_TEST_SLOW OR DEFINED ENV{LTC_TEST_SLOW}))
    add_test(NAME fuzz.replay_${l}_slow COMMAND replay_${l} "${CMAKE_CURRENT_SOURCE_DIR}/slow/${l}")
    set_tests_properties(fuzz.replay_${l}_slow PROPERTIES LABELS fuzz TIMEOUT 600)
  endif()
  if(LTC_BUILD_FUZZERS)
    add_executable(fuzz_${l} fuzz_${l}.c)
    target_link_libraries(fuzz_${l} PRIVATE ${LTC_FUZZ_${l}_LIBS})
    target_include_directories(fuzz_${l} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(fuzz_${l} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${l} PRIVATE -fsanitize=fuzzer)
    ltc_strict(fuzz_${l})
  endif()
endforeach()
