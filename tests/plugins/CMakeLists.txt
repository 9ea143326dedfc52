# Plugin tests: every file of tests/data, golden values, round trips, hostile input, the one-tinygltf
# link, and `ltcir info`.
if(NOT LTC_BUILD_PLUGINS)
  return()
endif()
enable_language(CXX) # the plugins' imported dependencies carry C++ compile features
set(_out "${CMAKE_CURRENT_BINARY_DIR}/out")
file(MAKE_DIRECTORY "${_out}")
set(_defs "LTC_TEST_OUT_DIR=\"${_out}\"")
ltc_add_test_cases(test_plugin_exr AREA plugins SOURCES test_exr.c
  CASES golden_xor golden_pixels lossy_b44 dwa_unsupported malformed limits roundtrip atomic_write uint_channel
        depth_only equirect_check
  LIBS ltcir_plugin_exr ltcir_plugin_common DEFS ${_defs})
ltc_add_test_cases(test_plugin_mesh AREA plugins SOURCES test_mesh.c
  CASES drc_counts drc_hostile gltf_models gltf_wrong_types draco_agrees gltf_transforms gltf_uri_containment
        gltf_hostile glb_roundtrip glb_vertex_material textures_match_png png_roundtrip registry_rules normals_world
  LIBS ltcir_plugin_all DEFS ${_defs})
ltc_add_test_cases(test_plugin_file_io AREA plugins SOURCES test_file_io.c
  CASES write_to_directory fifo_refused temp_names watched_load png_encoding_chunks LIBS ltcir_plugin_all DEFS ${_defs})
ltc_add_test_cases(test_plugin_gltf_checks AREA plugins SOURCES test_gltf_checks.c
  CASES gltf_refused gltf_dropped_warned empty_mesh vertex_material_load vertex_material_refused
        vertex_material_draco LIBS ltcir_plugin_all DEFS ${_defs})
ltc_add_test_cases(test_plugin_nerf AREA plugins SOURCES test_nerf.c
  CASES blender_datasets png_dataset malformed_json bad_intrinsics LIBS ltcir_plugin_all DEFS ${_defs})

find_package(PNG REQUIRED) # test_plugin_loaders writes 16-bit PNG files with libpng
# the generator of tests/data/colmap/sphere_tiles (tests/data/colmap/make.sh runs it; colmap_data_current too)
add_executable(make_colmap_data make_colmap_data.c)
target_link_libraries(make_colmap_data PRIVATE ltcir_plugin_all)
ltc_strict(make_colmap_data)
ltc_add_test_cases(test_plugin_loaders AREA plugins SOURCES test_loaders.c
  CASES jpeg_frames jpeg_truncated jpeg_exif png16 nerf_per_frame nerf_json_memory nerf_masks colmap_cameras
        colmap_bad colmap_similarity colmap_data_current obj_ply_gbuffers mesh_bad mesh_similarity gltf_jpeg_texture
        colmap_distortion
  LIBS ltcir_plugin_all PNG::PNG DEFS ${_defs} "LTC_MAKE_COLMAP_DATA=\"$<TARGET_FILE:make_colmap_data>\"")
add_dependencies(test_plugin_loaders make_colmap_data)

if(TARGET ltcir)
  add_test(NAME plugins.info_command COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/info_check.sh $<TARGET_FILE:ltcir>
           ${LTC_TEST_DATA})
  set_tests_properties(plugins.info_command PROPERTIES LABELS plugins TIMEOUT 120)
endif()

# The same programs with their inputs gone (LTC_TEST_DATA pointing at a folder that does not exist) fail
# cleanly, naming the missing files; so do a fuzz replay and the `ltcir info` check.
if(TARGET ltcir)
  set(_ltcir $<TARGET_FILE:ltcir>)
else()
  set(_ltcir -)
endif()
add_test(NAME plugins.missing_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/missing_input.sh ${CMAKE_CURRENT_BINARY_DIR}/no-such-data ${_ltcir}
          $<TARGET_FILE:replay_exr> $<TARGET_FILE:test_plugin_exr> $<TARGET_FILE:test_plugin_mesh>
          $<TARGET_FILE:test_plugin_nerf> $<TARGET_FILE:test_plugin_loaders>)
set_tests_properties(plugins.missing_input PROPERTIES LABELS plugins TIMEOUT 300)

# One tinygltf in a program: ltcir (which links plugin_gltf and plugin_draco) must not need libdraco.so (whose
# own tinygltf would then interpose), and must define tinygltf's loader exactly once.
if(TARGET ltcir AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME plugins.one_tinygltf
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:ltcir> -DNM=${CMAKE_NM} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_one_tinygltf.cmake)
  set_tests_properties(plugins.one_tinygltf PROPERTIES LABELS plugins)
endif()

# The installed plugin package, used from a separate C/C++ project; then the examples (examples/) against the
# same install (shade_gltf where the pthread port is built).
if(NOT CMAKE_CROSSCOMPILING AND NOT LTC_SANITIZE AND NOT LTC_BUILD_FUZZERS)
  if(LTC_HAVE_PTHREAD_PORT)
    set(_ltc_examples_pthread ON)
  else()
    set(_ltc_examples_pthread OFF)
  endif()
  add_test(NAME plugins.installed_consumer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/consumer-work ${CMAKE_COMMAND} ${LTC_TEST_DATA} ${_ltc_examples_pthread})
  set_tests_properties(plugins.installed_consumer PROPERTIES LABELS "plugins;install" TIMEOUT 600)
endif()
