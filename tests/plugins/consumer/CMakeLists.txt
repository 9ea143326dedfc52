# A downstream project that loads files through the *installed* plugin targets (tests/plugins/consumer/run.sh).
cmake_minimum_required(VERSION 3.20)
project(ltcir_plugin_consumer C CXX) # CXX: the plugins are partly C++ (link with the C++ driver)
find_package(ltcir 0.1 CONFIG REQUIRED) # no COMPONENTS: every component the installation has, plugins included
add_executable(plugin_consumer plugin_consumer.c)
target_link_libraries(plugin_consumer PRIVATE ltcir::plugin_all)
