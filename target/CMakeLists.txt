# target/: the bare-metal side of the node (issue 17). On the host only the PIL link's message
# definitions (an interface library the bench uses); in the cortex-m4 build also the startup, the
# semihosting calls and the PIL firmware emb-pil.elf for QEMU's mps2-an386.
add_library(emb_pil_protocol INTERFACE)
target_include_directories(emb_pil_protocol INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emb_pil_protocol INTERFACE emb_node)

if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  return()
endif()

# No heap: every allocation entry point is wrapped and no __wrap_ symbol exists, so the link fails
# (undefined reference to `__wrap_malloc`, ...) the moment anything in a firmware reaches one.
set(emb_heap_symbols malloc calloc realloc free _malloc_r _calloc_r _realloc_r _free_r _Znwj _Znaj _ZnwjRKSt9nothrow_t
    _ZnajRKSt9nothrow_t _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj __cxa_allocate_exception __cxa_throw)
list(TRANSFORM emb_heap_symbols PREPEND "-Wl,--wrap=")

# emb-pil.elf: the node behind the PIL link, with the instruction probes. emb-node-image.elf: the
# node alone (its flash and RAM are the node's figures).
foreach(fw IN ITEMS emb-pil emb-node-image)
  if(fw STREQUAL "emb-pil")
    add_executable(${fw} src/startup.c src/semihosting.c src/pil_main.cpp)
  else()
    add_executable(${fw} src/startup.c src/semihosting.c src/node_image.cpp)
  endif()
  set_target_properties(${fw} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
  target_include_directories(${fw} PRIVATE include)
  target_link_libraries(${fw} PRIVATE emb_node emb_pil_protocol emb_warnings)
  if(fw STREQUAL "emb-node-image")
    target_link_libraries(${fw} PRIVATE emb_can)
  endif()
  target_link_options(${fw} PRIVATE ${emb_heap_symbols} -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld
                      -Wl,-Map=$<TARGET_FILE_DIR:${fw}>/${fw}.map -Wl,--print-memory-usage)
  add_custom_command(TARGET ${fw} POST_BUILD COMMAND ${CMAKE_SIZE} -A $<TARGET_FILE:${fw}>
                     > $<TARGET_FILE_DIR:${fw}>/${fw}.size.txt VERBATIM)
endforeach()
