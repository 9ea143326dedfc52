# File-format plugins, each its own static library behind include/ltcir/plugin.h, exported as
# ltcir::plugin_<name>. Public plugin headers live in plugins/include/ltcir/ and install beside core's.
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_path(LTC_TINYGLTF_INCLUDE tiny_gltf.h REQUIRED)
find_path(LTC_STB_INCLUDE stb_image.h PATHS /usr/include/stb REQUIRED)
find_path(LTC_DRACO_INCLUDE draco/compression/decode.h REQUIRED)
find_path(LTC_TINYOBJ_INCLUDE tiny_obj_loader.h REQUIRED)

if(LTC_BUILD_FUZZERS)
  # coverage instrumentation for libFuzzer in the plugins (the harnesses link -fsanitize=fuzzer)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LTC_BUILD_FUZZERS needs clang (-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# ltc_add_plugin(<name> SOURCES ... [LIBS ...] [PRIVATE_LIBS ...])
function(ltc_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(ltcir_plugin_${name} STATIC ${P_SOURCES})
  add_library(ltcir::plugin_${name} ALIAS ltcir_plugin_${name})
  set_target_properties(ltcir_plugin_${name} PROPERTIES EXPORT_NAME plugin_${name}
                        OUTPUT_NAME ltcir_plugin_${name})
  target_include_directories(ltcir_plugin_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(ltcir_plugin_${name} PUBLIC ltcir_core ${P_LIBS} PRIVATE ${P_PRIVATE_LIBS})
  ltc_strict(ltcir_plugin_${name})
  install(TARGETS ltcir_plugin_${name} EXPORT ltcirPluginsTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

ltc_add_plugin(common SOURCES common/file_io.c)
ltc_add_plugin(exr SOURCES exr/exr.c LIBS ltcir_plugin_common OpenEXR::OpenEXRCore)

ltc_add_plugin(png SOURCES png/png.c LIBS ltcir_plugin_common PRIVATE_LIBS PNG::PNG)
ltc_add_plugin(jpeg SOURCES jpeg/jpeg.c jpeg/exif.c LIBS ltcir_plugin_common PRIVATE_LIBS JPEG::JPEG)
# a dataset frame's image (EXR, PNG, JPEG) and mask, for the dataset readers
ltc_add_plugin(frame SOURCES frame/frame.c LIBS ltcir_plugin_common ltcir_plugin_exr ltcir_plugin_png ltcir_plugin_jpeg)
# Draco: the static libdraco.a (draco::draco_static). libdraco.so also exports a full tinygltf; the static
# archive's tinygltf objects are only pulled by draco's own glTF I/O, which we never call, so the one
# tinygltf in a program is plugin_gltf's (tests/plugins checks the link: no libdraco.so, one definition).
ltc_add_plugin(draco SOURCES draco/draco.cc LIBS ltcir_plugin_common PRIVATE_LIBS draco::draco_static)
# glTF: tinygltf 2.7 (header, the implementation compiled once in gltf.cc) with nlohmann-json; tinygltf's own
# stb image paths and file system are compiled out (textures go through plugin_png, files through ltc_io).
ltc_add_plugin(gltf SOURCES gltf/gltf.cc LIBS ltcir_plugin_common ltcir_plugin_draco ltcir_plugin_png ltcir_plugin_jpeg
               PRIVATE_LIBS nlohmann_json::nlohmann_json)
target_include_directories(ltcir_plugin_gltf SYSTEM PRIVATE ${LTC_TINYGLTF_INCLUDE})
ltc_add_plugin(nerf SOURCES nerf/nerf.c LIBS ltcir_plugin_common ltcir_plugin_frame)
ltc_add_plugin(colmap SOURCES colmap/colmap.c LIBS ltcir_plugin_common ltcir_plugin_frame)
ltc_add_plugin(ply SOURCES ply/ply.c LIBS ltcir_plugin_common)
# OBJ: tinyobjloader 2.0 rc10 (header, the implementation compiled once in obj.cc, as tinygltf in gltf.cc)
ltc_add_plugin(obj SOURCES obj/obj.cc LIBS ltcir_plugin_common ltcir_plugin_png ltcir_plugin_jpeg)
target_include_directories(ltcir_plugin_obj SYSTEM PRIVATE ${LTC_TINYOBJ_INCLUDE})
ltc_add_plugin(all SOURCES all/all.c all/dataset.c LIBS ltcir_plugin_exr ltcir_plugin_png ltcir_plugin_draco ltcir_plugin_gltf
               ltcir_plugin_nerf ltcir_plugin_jpeg ltcir_plugin_colmap ltcir_plugin_ply ltcir_plugin_obj ltcir_plugin_frame)

# The installed package: the plugin targets carry their dependencies as (link-only) imported targets, so the
# package config's `plugins` component finds them for the consumer (the core and port components do not look for
# them). Programs that link a plugin need a C++ linker (CXX enabled).
install(DIRECTORY include/ltcir DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_property(GLOBAL APPEND_STRING PROPERTY LTC_CONFIG_DEPENDENCIES
  "find_dependency(OpenEXR 3.1 CONFIG)\nfind_dependency(PNG)\nfind_dependency(JPEG)\nfind_dependency(draco CONFIG)\nfind_dependency(nlohmann_json 3 CONFIG)\n")
