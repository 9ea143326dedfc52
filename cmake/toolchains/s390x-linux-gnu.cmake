# 64-bit big-endian IBM Z (s390x) Linux with Debian's cross gcc (gcc-s390x-linux-gnu, libc6-dev-s390x-cross);
# tests run under qemu-s390x. The target that proves ltcir's binary formats are read correctly on a
# big-endian host (32-bit `long` and pointers are covered by the Cortex-M build).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR s390x)
set(CMAKE_C_COMPILER s390x-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER s390x-linux-gnu-g++)
# With -std=c99, GCC evaluates float arithmetic in double on s390x (FLT_EVAL_METHOD 1, for the old ABI),
# which turns every float expression into a -Wdouble-promotion error and makes float results differ from
# every other target. The hardware has single-precision instructions: use them (FLT_EVAL_METHOD 0, as in
# GCC's gnu99 mode).
set(CMAKE_C_FLAGS_INIT "-fexcess-precision=fast")
set(CMAKE_CXX_FLAGS_INIT "-fexcess-precision=fast")
set(CMAKE_FIND_ROOT_PATH /usr/s390x-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
find_program(LTC_QEMU_S390X qemu-s390x)
if(LTC_QEMU_S390X)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${LTC_QEMU_S390X} -L /usr/s390x-linux-gnu)
endif()
