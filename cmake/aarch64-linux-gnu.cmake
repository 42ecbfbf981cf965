# CMake toolchain for fedec on 64-bit ARM Linux (Jetson-class robot computers), built on
# an x86-64 Debian 12 host with Debian's cross compiler (g++-aarch64-linux-gnu) against a
# sysroot of Debian 12 arm64 packages. deploy/cross-arm64.sh makes the sysroot and passes
# it; by hand:
#
#   cmake -S . -B build-arm64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
#         -DFEDEC_ARM64_SYSROOT=/abs/path/to/sysroot -DFEDEC_NATIVE=OFF
#
# Tests and gtest discovery run the aarch64 binaries under qemu-user
# (CMAKE_CROSSCOMPILING_EMULATOR), with the sysroot as qemu's library prefix.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

# try_compile projects re-read this file: hand them the sysroot too.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES FEDEC_ARM64_SYSROOT FEDEC_ARM64_EMULATOR)
if(NOT FEDEC_ARM64_SYSROOT AND DEFINED ENV{FEDEC_ARM64_SYSROOT})
  set(FEDEC_ARM64_SYSROOT "$ENV{FEDEC_ARM64_SYSROOT}")
endif()
if(NOT FEDEC_ARM64_SYSROOT OR NOT EXISTS "${FEDEC_ARM64_SYSROOT}/usr/include/stdio.h")
  message(FATAL_ERROR "aarch64-linux-gnu.cmake: FEDEC_ARM64_SYSROOT='${FEDEC_ARM64_SYSROOT}' "
                      "is not a Debian arm64 sysroot (no usr/include/stdio.h); "
                      "deploy/cross-arm64.sh deps makes one")
endif()
set(FEDEC_ARM64_SYSROOT "${FEDEC_ARM64_SYSROOT}" CACHE PATH "Debian arm64 sysroot")

set(CMAKE_SYSROOT "${FEDEC_ARM64_SYSROOT}")
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# The multiarch library folder of the sysroot is where Debian's crt files and libraries
# live; -B lets the cross driver find crt1.o/crti.o there.
set(_fedec_multiarch "${FEDEC_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu")
set(CMAKE_C_FLAGS_INIT "-B${_fedec_multiarch}")
set(CMAKE_CXX_FLAGS_INIT "-B${_fedec_multiarch}")

# Look for headers, libraries and CMake packages only in the sysroot, programs only on
# the host.
set(CMAKE_FIND_ROOT_PATH "${FEDEC_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${FEDEC_ARM64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${_fedec_multiarch}/pkgconfig:${FEDEC_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

if(NOT FEDEC_ARM64_EMULATOR)
  set(FEDEC_ARM64_EMULATOR qemu-aarch64-static)
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR "${FEDEC_ARM64_EMULATOR};-L;${FEDEC_ARM64_SYSROOT}")
