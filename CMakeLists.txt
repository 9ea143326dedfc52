cmake_minimum_required(VERSION 3.20)
# The version lives in one place: include/ltcir/ltcir.h.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/ltcir/ltcir.h" _ltc_ver REGEX "^#define LTC_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE ".*MAJOR ([0-9]+).*MINOR ([0-9]+).*PATCH ([0-9]+).*" "\\1.\\2.\\3" _ltc_ver "${_ltc_ver}")
project(ltcir VERSION ${_ltc_ver} LANGUAGES C
        DESCRIPTION "Multiview inverse rendering with Linearly Transformed Cosines")

# ---- options (all prefixed LTC_) -------------------------------------------------------------
set(LTC_SIMD "auto" CACHE STRING "SIMD back end: auto|avx512|avx2|sse2|neon|scalar")
set_property(CACHE LTC_SIMD PROPERTY STRINGS auto avx512 avx2 sse2 neon scalar)
set(LTC_PORT "pthread" CACHE STRING "Default threading port for the tools: pthread|serial")
set_property(CACHE LTC_PORT PROPERTY STRINGS pthread serial)
option(LTC_BUILD_PLUGINS "Build the file-format plugins (OpenEXR, glTF, Draco, dataset)" ON)
option(LTC_BUILD_TESTS "Build the unit and property tests" ON)
option(LTC_BUILD_FUZZERS "Build libFuzzer harnesses (needs clang); replay drivers are always built with tests" OFF)
option(LTC_BUILD_TOOLS "Build the ltcir command-line tool and the benchmarks" ON)
option(LTC_WERROR "Treat warnings as errors (development and CI: cmake --preset dev, .ci/run)" OFF)
option(LTC_CORE_DOUBLE "Build core's double-precision reference paths (core/ref/); OFF for single-precision FPUs" ON)
set(LTC_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined or thread (empty: none)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(LtcCompile)
include(LtcSimd)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(LTC_PORT STREQUAL "pthread" AND NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(LTC_HAVE_PTHREAD_PORT ON)
else()
  set(LTC_HAVE_PTHREAD_PORT OFF)
endif()

if(LTC_SANITIZE)
  add_compile_options(-fsanitize=${LTC_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${LTC_SANITIZE})
endif()
# Plugins append the packages their installed targets need (the CMake package's `plugins` component looks for
# them, the other components do not) with
#   set_property(GLOBAL APPEND_STRING PROPERTY LTC_CONFIG_DEPENDENCIES "find_dependency(X)\n")

# ---- ltcir/config.h: the choices this build was made with, for every header (through status.h) -------------
# Generated into the build tree's include/ (a PUBLIC include directory of ltcir::core) and installed beside the
# other headers, so a consumer sees LTC_CORE_DOUBLE & co. without repeating -D flags.
math(EXPR LTC_CONFIG_VERSION_NUMBER "${PROJECT_VERSION_MAJOR} * 10000 + ${PROJECT_VERSION_MINOR} * 100 + ${PROJECT_VERSION_PATCH}")
string(REPLACE ";" " " LTC_CONFIG_SIMD_BACKENDS "${LTC_SIMD_BACKENDS}")
foreach(be scalar sse2 avx2 avx512 neon)
  string(TOUPPER "${be}" BE)
  if(be IN_LIST LTC_SIMD_BACKENDS)
    set(LTC_CONFIG_HAVE_SIMD_${BE} 1)
  else()
    set(LTC_CONFIG_HAVE_SIMD_${BE} 0)
  endif()
endforeach()
foreach(v LTC_HAVE_PTHREAD_PORT LTC_BUILD_PLUGINS)
  if(${v})
    set(${v}_01 1)
  else()
    set(${v}_01 0)
  endif()
endforeach()
set(LTC_CONFIG_INCLUDE_DIR "${PROJECT_BINARY_DIR}/include")
configure_file(cmake/config.h.in "${LTC_CONFIG_INCLUDE_DIR}/ltcir/config.h" @ONLY)
install(FILES "${LTC_CONFIG_INCLUDE_DIR}/ltcir/config.h" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ltcir)

add_subdirectory(core)
add_subdirectory(ports)
if(LTC_BUILD_PLUGINS)
  add_subdirectory(plugins)
endif()
if(LTC_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(LTC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install: headers, libraries, CMake package, pkg-config ----------------------------------
include(CMakePackageConfigHelpers)
get_property(LTC_CONFIG_EXTRA_DEPENDENCIES GLOBAL PROPERTY LTC_CONFIG_DEPENDENCIES)
install(DIRECTORY include/ltcir DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR}) # share/doc/ltcir/LICENSE
# one export set per component of the package (ltcirConfig.cmake.in): core, port_serial, port_pthread, plugins
set(LTC_PACKAGE_COMPONENTS core port_serial)
install(EXPORT ltcirCoreTargets NAMESPACE ltcir:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ltcir)
install(EXPORT ltcirPortSerialTargets NAMESPACE ltcir:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ltcir)
if(LTC_HAVE_PTHREAD_PORT)
  list(APPEND LTC_PACKAGE_COMPONENTS port_pthread)
  install(EXPORT ltcirPortPthreadTargets NAMESPACE ltcir:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ltcir)
endif()
if(LTC_BUILD_PLUGINS)
  list(APPEND LTC_PACKAGE_COMPONENTS plugins)
  install(EXPORT ltcirPluginsTargets NAMESPACE ltcir:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ltcir)
endif()
# the plugins' find_dependency() lines, run by the plugins component only, where a missing package makes that
# component not found instead of failing the whole find_package(ltcir)
string(REPLACE "find_dependency(" "_ltcir_plugin_dependency(" LTC_CONFIG_PLUGIN_DEPENDENCIES
       "${LTC_CONFIG_EXTRA_DEPENDENCIES}")
configure_package_config_file(cmake/ltcirConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/ltcirConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ltcir)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/ltcirConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ltcirConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/ltcirConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ltcir)
# relocatable pkg-config files: the prefix is found relative to the .pc file itself
file(RELATIVE_PATH LTC_PC_RELATIVE_PREFIX "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
string(REGEX REPLACE "/$" "" LTC_PC_RELATIVE_PREFIX "${LTC_PC_RELATIVE_PREFIX}")
configure_file(cmake/ltcir.pc.in "${CMAKE_CURRENT_BINARY_DIR}/ltcir.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ltcir.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(LTC_HAVE_PTHREAD_PORT)
  configure_file(cmake/ltcir-pthread.pc.in "${CMAKE_CURRENT_BINARY_DIR}/ltcir-pthread.pc" @ONLY)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ltcir-pthread.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()

message(STATUS "ltcir ${PROJECT_VERSION}: SIMD=${LTC_SIMD_RESOLVED} (built back ends: ${LTC_SIMD_BACKENDS}) "
               "port=${LTC_PORT} plugins=${LTC_BUILD_PLUGINS} tests=${LTC_BUILD_TESTS} tools=${LTC_BUILD_TOOLS}")
