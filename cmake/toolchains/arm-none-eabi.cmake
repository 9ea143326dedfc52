# Bare-metal Arm Cortex-M with Debian's arm-none-eabi gcc and newlib (gcc-arm-none-eabi,
# libnewlib-arm-none-eabi), hard float.
#   cmake -S . -B build-cm4 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-none-eabi.cmake [-DLTC_CORTEX_M=m7]
#         -DLTC_BUILD_PLUGINS=OFF -DLTC_BUILD_TOOLS=OFF
# LTC_CORTEX_M: m4f (Cortex-M4F, single-precision FPv4; the default) or m7 (Cortex-M7, double-precision FPv5).
# Executables (tests, the firmware example) link newlib with semihosting (rdimon) and a start-up file for
# QEMU's MPS2 boards (cmake/cortex-m/), and CTest runs them under qemu-system-arm: mps2-an386 for the M4F,
# mps2-an500 for the M7.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
if(NOT LTC_CORTEX_M)
  set(LTC_CORTEX_M m4f)
endif()
set(LTC_CORTEX_M "${LTC_CORTEX_M}" CACHE STRING "Cortex-M variant: m4f or m7")
if(LTC_CORTEX_M STREQUAL "m7")
  set(_ltc_cpu "-mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16")
  set(LTC_QEMU_MACHINE mps2-an500)
else()
  set(_ltc_cpu "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
  set(LTC_QEMU_MACHINE mps2-an386)
endif()
set(CMAKE_C_FLAGS_INIT "${_ltc_cpu} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${_ltc_cpu} -ffunction-sections -fdata-sections")
get_filename_component(_ltc_cm_dir "${CMAKE_CURRENT_LIST_DIR}/../cortex-m" ABSOLUTE)
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_ltc_cpu} --specs=rdimon.specs -T ${_ltc_cm_dir}/mps2.ld -Wl,--gc-sections")
# every executable adds this start-up source (tests/CMakeLists.txt and the firmware example do)
set(LTC_BAREMETAL_STARTUP "${_ltc_cm_dir}/startup.c")
set(CMAKE_CROSSCOMPILING_EMULATOR "${_ltc_cm_dir}/run-qemu.sh;${LTC_QEMU_MACHINE}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
