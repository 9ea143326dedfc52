add_library(ltcir_tool_common STATIC common/tool.c common/tool_args.c common/tool_outputs.c common/tool_pixel.c common/budget.c
            common/budget_jobs.c)
# the budget jobs call core's internal kernels
target_include_directories(ltcir_tool_common PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_include_directories(ltcir_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(ltcir_tool_common PUBLIC ltcir_core ltcir_port_serial)
# every file the tools write goes through tool_outputs.c, on the plugins' file layer (libc only; compiled in
# here when the plugins are not built)
if(TARGET ltcir_plugin_common)
  target_link_libraries(ltcir_tool_common PUBLIC ltcir_plugin_common)
else()
  target_sources(ltcir_tool_common PRIVATE ${PROJECT_SOURCE_DIR}/plugins/common/file_io.c)
  target_include_directories(ltcir_tool_common PUBLIC ${PROJECT_SOURCE_DIR}/plugins/include)
endif()
if(LTC_CORE_DOUBLE) # the double references and trainers (core/ref/) behind the budget jobs and the commands
  target_link_libraries(ltcir_tool_common PUBLIC ltcir_ref)
endif()
# clock_gettime, isatty, fileno are POSIX
target_compile_definitions(ltcir_tool_common PRIVATE _POSIX_C_SOURCE=200809L)
if(LTC_HAVE_PTHREAD_PORT)
  target_link_libraries(ltcir_tool_common PUBLIC ltcir_port_pthread)
  target_compile_definitions(ltcir_tool_common PRIVATE LTC_TOOL_HAVE_PTHREAD=1)
endif()
if(LTC_BUILD_PLUGINS) # tool_load_bytes: a file's load, measured
  target_link_libraries(ltcir_tool_common PUBLIC ltcir_plugin_common)
  target_compile_definitions(ltcir_tool_common PRIVATE LTC_TOOL_HAVE_PLUGINS=1)
endif()
ltc_strict(ltcir_tool_common)

add_executable(ltcir
  ltcir/main.c
  ltcir/cmd_demo.c
  ltcir/cmd_version.c
  ltcir/cmd_budget.c
)
# the tools reach core's internal kernels headers for per-back-end entry points
target_include_directories(ltcir PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(ltcir PRIVATE ltcir_tool_common)
# ---- integration kernels: ltcir integrate
target_sources(ltcir PRIVATE ltcir/cmd_integrate.c)
# ---- plugins: ltcir info  (guard with if(LTC_BUILD_PLUGINS))
if(LTC_BUILD_PLUGINS)
  enable_language(CXX) # the plugins are partly C++ and carry C++ compile features
  target_sources(ltcir PRIVATE ltcir/cmd_info.c common/tool_images.c common/tool_dataset.c) # info; the demo's and
  # render's images; the commands' dataset paths
  target_link_libraries(ltcir PRIVATE ltcir_plugin_all)
  target_compile_definitions(ltcir PRIVATE LTC_CLI_HAVE_PLUGINS=1)
endif()
# ---- mapper: ltcir mapper, mapper-report, fit-mapper
if(LTC_CORE_DOUBLE) # the fitters and the report use core/ref (double precision)
  target_sources(ltcir PRIVATE ltcir/cmd_mapper.c ltcir/cmd_principled.c)
  target_compile_definitions(ltcir PRIVATE LTC_CLI_HAVE_MAPPER=1)
endif()
# ---- light fitting: ltcir light-fit (reads EXR; its rendered-error references are core/ref, double)
if(LTC_BUILD_PLUGINS AND LTC_CORE_DOUBLE)
  target_sources(ltcir PRIVATE ltcir/cmd_light_fit.c)
  target_compile_definitions(ltcir PRIVATE LTC_CLI_HAVE_LIGHT_FIT=1)
  # ---- rendering: ltcir render (LTC and its Monte Carlo reference), ltcir eval (metrics in double)
  target_sources(ltcir PRIVATE ltcir/cmd_render.c ltcir/cmd_eval.c ltcir/eval_split.c ltcir/cmd_invert.c
                               ltcir/invert_outputs.c)
  target_compile_definitions(ltcir PRIVATE LTC_CLI_HAVE_RENDER=1)
  # invert's report.json (Debian's libcjson-dev, scripts/setup-debian.sh)
  find_package(cJSON REQUIRED CONFIG)
  target_link_libraries(ltcir PRIVATE cjson)
endif()
ltc_strict(ltcir)
install(TARGETS ltcir RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(ltcir-bench
  bench/main.c
  bench/bench_common.c
  bench/bench_simd.c
)
target_include_directories(ltcir-bench PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(ltcir-bench PRIVATE ltcir_tool_common)
# ---- integration kernels: ltcir-bench integrate
target_sources(ltcir-bench PRIVATE bench/bench_integrate.c)
if(LTC_CORE_DOUBLE) # integrate --grazing: against the double references of core/ref
  target_sources(ltcir-bench PRIVATE bench/bench_grazing.c)
endif()
if(TARGET ltcir_plugin_exr) # integrate --models FILE.exr reads environment maps
  target_link_libraries(ltcir-bench PRIVATE ltcir_plugin_exr) # integrate
  target_compile_definitions(ltcir-bench PRIVATE LTC_BENCH_HAVE_EXR=1) # integrate
endif() # integrate
# ---- mapper: ltcir-bench mapper
target_sources(ltcir-bench PRIVATE bench/bench_mapper.c)
# ---- scene: ltcir-bench bvh (the Blender meshes through the plugins, else a procedural mesh only)
target_sources(ltcir-bench PRIVATE bench/bench_bvh.c)
# the speed anchor, optional: Embree 3 (Debian's libembree-dev, scripts/setup-debian.sh --all)
find_package(embree 3 QUIET)
if(embree_FOUND)
  target_sources(ltcir-bench PRIVATE bench/bench_embree.c)
  target_link_libraries(ltcir-bench PRIVATE embree)
  target_compile_definitions(ltcir-bench PRIVATE LTC_BENCH_HAVE_EMBREE=1)
  message(STATUS "ltcir-bench bvh: Embree ${embree_VERSION} as the speed anchor")
endif()
# ---- renderer: ltcir-bench render (a Blender dataset through the plugins, else the in-memory UV sphere)
target_sources(ltcir-bench PRIVATE bench/bench_render.c)
if(LTC_BUILD_PLUGINS)
  enable_language(CXX)
  target_link_libraries(ltcir-bench PRIVATE ltcir_plugin_all)
  target_compile_definitions(ltcir-bench PRIVATE LTC_BENCH_HAVE_PLUGINS=1
                             "LTC_BENCH_DATA_DIR=\"${PROJECT_SOURCE_DIR}/tests/data\"")
endif()
ltc_strict(ltcir-bench)
install(TARGETS ltcir-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
