# Cross-compiling for aarch64 (scripts/setup.sh test-arm64): Debian's
# g++-aarch64-linux-gnu against an arm64 sysroot made apart by mmdebstrap
# (never install :arm64 packages into the host: they replace its libtorch,
# OpenCV and python3). The sysroot comes from the environment, since CMake
# reads this file more than once:
#   AGRONAV_ARM64_SYSROOT=DIR cmake -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake ...
# Test binaries run under qemu-aarch64-static -L DIR.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
if(NOT DEFINED ENV{AGRONAV_ARM64_SYSROOT})
  message(FATAL_ERROR "set AGRONAV_ARM64_SYSROOT to the arm64 sysroot (scripts/setup.sh test-arm64 makes one)")
endif()
set(CMAKE_SYSROOT $ENV{AGRONAV_ARM64_SYSROOT})
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH ${CMAKE_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# As scripts/setup.sh runs the tests: a Cortex-A76 unless AGRONAV_QEMU_CPU names another.
if(DEFINED ENV{AGRONAV_QEMU_CPU})
  set(AGRONAV_QEMU_CPU $ENV{AGRONAV_QEMU_CPU})
else()
  set(AGRONAV_QEMU_CPU cortex-a76)
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -cpu ${AGRONAV_QEMU_CPU} -L ${CMAKE_SYSROOT})
