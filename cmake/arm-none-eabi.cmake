# Toolchain file for the Cortex-M4F target (issue 17): Debian's gcc-arm-none-eabi 12.2 with newlib
# (libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib). Bare metal: no OS, no heap, no
# exceptions, no RTTI. The FPU is single precision (fpv4-sp-d16): double is emulated in software
# by libgcc, which is why the hot path's scalar type is a build-time choice (issue 17 item 2).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_NM arm-none-eabi-nm)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy)
set(CMAKE_SIZE arm-none-eabi-size)
# A test program cannot run (nor link without a startup file) on the build machine.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(EMB_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
# -ffunction-sections/-fdata-sections with --gc-sections keep only what the firmware reaches, so
# that the flash figure is the node's, not the whole library's.
set(CMAKE_C_FLAGS_INIT "${EMB_MCU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${EMB_MCU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${EMB_MCU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${EMB_MCU_FLAGS} -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
