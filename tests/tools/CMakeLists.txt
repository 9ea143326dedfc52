# The command-line conventions of ltcir and ltcir-bench (tools/common/tool_args.h), one CTest test per case of
# cli_check.sh; and ltcir-bench installed beside ltcir.
if(TARGET ltcir AND TARGET ltcir-bench AND NOT CMAKE_CROSSCOMPILING)
  find_program(LTC_BASH bash)
  if(LTC_BASH)
    foreach(c no_args help command_help version unknown values conflict missing_file out_dir clamp_note
              help_matches_parser bench)
      add_test(NAME tools.cli_${c} COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.sh ${c}
               $<TARGET_FILE:ltcir> $<TARGET_FILE:ltcir-bench> ${PROJECT_VERSION})
      set_tests_properties(tools.cli_${c} PROPERTIES LABELS tools TIMEOUT 300 SKIP_RETURN_CODE 77)
    endforeach()
    if(LTC_BUILD_PLUGINS AND LTC_CORE_DOUBLE)
      foreach(c frames split errors)
        add_test(NAME tools.render_${c} COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/render_check.sh ${c}
                 $<TARGET_FILE:ltcir> ${LTC_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/render-${c})
        set_tests_properties(tools.render_${c} PROPERTIES LABELS tools TIMEOUT 600)
      endforeach()
      # every tool's arenas sized from its job: info, render, invert --dry-run, demo --quick under ulimit -v 1000000
      # (not under sanitizers: their shadow memory is terabytes of address space)
      if(NOT LTC_SANITIZE)
        add_test(NAME tools.memory_limit COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/memory_limit.sh
                 $<TARGET_FILE:ltcir> ${LTC_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/memory-limit)
        set_tests_properties(tools.memory_limit PROPERTIES LABELS tools TIMEOUT 600)
      endif()
      # what ltcir writes and what it refuses (tools/common/tool_outputs.h)
      foreach(c dataset escape lone invert kill demo)
        add_test(NAME tools.outputs_${c} COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/outputs_check.sh ${c}
                 $<TARGET_FILE:ltcir> ${LTC_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/outputs-${c})
        set_tests_properties(tools.outputs_${c} PROPERTIES LABELS tools TIMEOUT 600)
      endforeach()
      # LDR photographs of the test split for the ldr case (tests/tools/make_ldr_data.c; scripts/make_ldr_capture.sh), and the capture cases
      enable_language(CXX) # the plugins are partly C++
      add_executable(make_ldr_data make_ldr_data.c)
      target_link_libraries(make_ldr_data PRIVATE ltcir_plugin_all)
      ltc_strict(make_ldr_data)
      foreach(c colmap memory ldr)
        add_test(NAME tools.capture_${c} COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/capture_check.sh ${c}
                 $<TARGET_FILE:ltcir> $<TARGET_FILE:make_ldr_data> ${LTC_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/capture-${c})
        set_tests_properties(tools.capture_${c} PROPERTIES LABELS tools TIMEOUT 600)
      endforeach()
      foreach(c run vertex resume errors)
        add_test(NAME tools.invert_${c} COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/invert_check.sh ${c}
                 $<TARGET_FILE:ltcir> ${LTC_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/invert-${c})
        set_tests_properties(tools.invert_${c} PROPERTIES LABELS tools TIMEOUT 600)
      endforeach()
    endif()
    # ltcir-bench render runs (a smoke test: --quick, no timing is judged) and checks every frame's arena peak
    add_test(NAME tools.bench_render_quick COMMAND $<TARGET_FILE:ltcir-bench> render --quick --data ${LTC_TEST_DATA})
    set_tests_properties(tools.bench_render_quick PROPERTIES LABELS tools TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "load average [^\n]* after")
    add_test(NAME install.tools COMMAND ${LTC_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${CMAKE_COMMAND}
             ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-work ${CMAKE_INSTALL_BINDIR})
    set_tests_properties(install.tools PROPERTIES LABELS "install;tools" TIMEOUT 300)
  endif()
endif()
