# The examples, built against the *installed* ltcir package (a downstream project of its own: configure it with
# -DCMAKE_PREFIX_PATH=<prefix>; the test plugins.installed_consumer, tests/plugins/consumer/run.sh, installs,
# builds and runs them):
#   readme       the README's C program (core only)
#   shade_gltf   loads a glTF with the plugins and shades every vertex through the pthread port (where the
#                installation has both components)
cmake_minimum_required(VERSION 3.20)
project(ltcir_examples C)
find_package(ltcir 0.1 CONFIG REQUIRED COMPONENTS core OPTIONAL_COMPONENTS port_pthread plugins)
add_executable(readme readme.c)
target_link_libraries(readme PRIVATE ltcir::core)
if(TARGET ltcir::plugin_all AND TARGET ltcir::port_pthread)
  enable_language(CXX) # the plugins are partly C++ (link with the C++ driver)
  add_executable(shade_gltf shade_gltf.c)
  target_link_libraries(shade_gltf PRIVATE ltcir::plugin_all ltcir::port_pthread)
endif()
