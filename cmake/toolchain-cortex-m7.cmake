# Cross toolchain for the bare-metal Cortex-M7 port (port/cortex-m7): arm-none-eabi GCC with
# newlib, double-precision FPU (FPv5-D16), hard-float ABI, Thumb-2. Used as
#   cmake -S port/cortex-m7 -B build-cortex-m7 -DCMAKE_TOOLCHAIN_FILE=../../cmake/toolchain-cortex-m7.cmake
#
# Floating point: -ffp-contract=off, because GCC's default (fast) fuses a*b+c into vfma.f64 on
# FPv5, which rounds once where the host (x86-64, no FMA) rounds twice; no -ffast-math of any
# kind. -fno-math-errno: std::sqrt then compiles to vsqrt.f64 alone, which IEEE 754 defines as
# correctly rounded, as the host's sqrtsd (without it GCC emits the same vsqrt.f64 plus a call to
# newlib's sqrt for negative input, to set errno; the values are the same either way, and nothing
# here reads errno). Eigen: no vectorization (there is none on an M7, and the host must sum in the
# same order) and no heap.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_RANLIB arm-none-eabi-ranlib)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")
set(CMAKE_OBJDUMP arm-none-eabi-objdump CACHE FILEPATH "")

# try_compile cannot link a bare-metal executable without our startup code and linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(FLOTILLA_M7_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(FLOTILLA_M7_COMMON_FLAGS
    "${FLOTILLA_M7_CPU_FLAGS} -ffp-contract=off -fno-math-errno -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${FLOTILLA_M7_COMMON_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
    "${FLOTILLA_M7_COMMON_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -DEIGEN_NO_MALLOC -DEIGEN_DONT_VECTORIZE")
set(CMAKE_ASM_FLAGS_INIT "${FLOTILLA_M7_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${FLOTILLA_M7_CPU_FLAGS} -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
