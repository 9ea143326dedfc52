# A downstream project that uses the *installed* ltcir package (tests/consumer/run.sh drives it).
#   CONSUMER_COMPONENTS empty: find_package(ltcir COMPONENTS core port_serial OPTIONAL_COMPONENTS port_pthread) and
#                              the consumer with each port it found
#   CONSUMER_COMPONENTS set:   exactly those components (run.sh configures with the plugins' dependencies made
#                              impossible to find); the consumer with the serial port where it was asked for
cmake_minimum_required(VERSION 3.20)
project(ltcir_consumer C)
set(CONSUMER_COMPONENTS "" CACHE STRING "the components to ask find_package(ltcir) for")
if(CONSUMER_COMPONENTS)
  find_package(ltcir 0.1 CONFIG REQUIRED COMPONENTS ${CONSUMER_COMPONENTS})
  # a component loads what it links and nothing more
  foreach(t IN ITEMS port_serial port_pthread plugin_all)
    string(REPLACE "plugin_all" "plugins" c "${t}")
    if(TARGET ltcir::${t} AND NOT c IN_LIST CONSUMER_COMPONENTS)
      message(FATAL_ERROR "consumer: find_package(ltcir COMPONENTS ${CONSUMER_COMPONENTS}) defined ltcir::${t}")
    endif()
  endforeach()
else()
  find_package(ltcir 0.1 CONFIG REQUIRED COMPONENTS core port_serial OPTIONAL_COMPONENTS port_pthread)
endif()
if(NOT TARGET ltcir::core)
  message(FATAL_ERROR "consumer: no ltcir::core")
endif()
if(TARGET ltcir::port_serial)
  add_executable(consumer consumer.c)
  target_link_libraries(consumer PRIVATE ltcir::core ltcir::port_serial)
endif()
if(TARGET ltcir::port_pthread)
  add_executable(consumer_pthread consumer.c)
  target_compile_definitions(consumer_pthread PRIVATE CONSUMER_PTHREAD=1)
  target_link_libraries(consumer_pthread PRIVATE ltcir::core ltcir::port_pthread)
endif()
