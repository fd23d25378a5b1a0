# Cross build for 64-bit ARM Linux (e.g. a Cortex-A72 onboard computer) on a Debian 12 host, with
# Debian's cross compiler (crossbuild-essential-arm64) and multiarch arm64 libraries
# (toolchains/install_deps.sh aarch64). Tests run under qemu-user: ctest prefixes every test
# command with CMAKE_CROSSCOMPILING_EMULATOR.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(LCV_CROSS_TRIPLET aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${LCV_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${LCV_CROSS_TRIPLET}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${LCV_CROSS_TRIPLET})

# Debian's cross compiler searches the multiarch folders (/usr/include/aarch64-linux-gnu,
# /usr/lib/aarch64-linux-gnu) itself; the sysroot is the host's root.
set(CMAKE_FIND_ROOT_PATH /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# Only arm64 libraries: never pick up the x86-64 ones in /usr/lib/x86_64-linux-gnu.
set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /lib/x86_64-linux-gnu)

# qemu-aarch64 runs the test binaries; -L gives it the arm64 loader and libc of the cross toolchain.
find_program(LCV_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${LCV_QEMU_AARCH64} -L /usr/${LCV_CROSS_TRIPLET})
