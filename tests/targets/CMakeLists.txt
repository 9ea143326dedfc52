# Memory budgets of the typical jobs (tools/common/budget_jobs.c): exact sizes, one byte less fails.
if(TARGET ltcir_tool_common)
  ltc_add_test_cases(test_budget AREA budget SOURCES test_budget.c CASES all_jobs detects_errors
    LIBS ltcir_tool_common)
endif()

# The firmware-style program: static memory, serial port, MLP mapper, gradation light. Built and run for
# every target (bare metal included); CI compares the Cortex-M4F's output with the host's.
add_executable(firmware_shade firmware_shade.c ${LTC_BAREMETAL_STARTUP})
target_link_libraries(firmware_shade PRIVATE ltcir_core ltcir_port_serial)
ltc_strict(firmware_shade)
add_test(NAME firmware.shade COMMAND firmware_shade)
set_tests_properties(firmware.shade PROPERTIES LABELS "firmware;target" PASS_REGULAR_EXPRESSION "firmware_shade ok")

# The demo's forward render, small: `ltcir demo --render-only` renders, checks its arena prediction and writes its
# images. The README's main job, `ltcir demo` (the mission: photographs, inversion, relighting), in --quick.
if(TARGET ltcir)
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/demo")
  add_test(NAME tools.demo COMMAND ltcir demo --render-only --size 48 --subdiv 2 --quiet
           --out "${CMAKE_CURRENT_BINARY_DIR}/demo")
  set_tests_properties(tools.demo PROPERTIES LABELS tools PASS_REGULAR_EXPRESSION "demo ok")
  if(LTC_BUILD_PLUGINS AND LTC_CORE_DOUBLE)
    file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/demo_mission")
    add_test(NAME tools.demo_mission COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_mission_check.sh
             $<TARGET_FILE:ltcir> "${CMAKE_CURRENT_BINARY_DIR}/demo_mission")
    set_tests_properties(tools.demo_mission PROPERTIES LABELS tools TIMEOUT 600)
  endif()
  if(LTC_BUILD_PLUGINS)
    add_test(NAME tools.demo_env COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_env_check.sh $<TARGET_FILE:ltcir>
             ${LTC_TEST_DATA} "${CMAKE_CURRENT_BINARY_DIR}/demo_env")
    set_tests_properties(tools.demo_env PROPERTIES LABELS tools TIMEOUT 120)
  endif()
endif()
