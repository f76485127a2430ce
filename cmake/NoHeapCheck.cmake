# emb_check_no_heap(<target>...): after each library is built, cmake/check_no_heap.cmake lists the
# symbols its objects need and fails the build on the heap, exceptions or iostreams. A stamp per
# library makes the check rerun whenever the library changes (and after a failure).
function(emb_check_no_heap)
  foreach(target IN LISTS ARGN)
    set(stamp "${CMAKE_BINARY_DIR}/no_heap/${target}.ok")
    add_custom_command(OUTPUT "${stamp}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_BINARY_DIR}/no_heap"
      COMMAND "${CMAKE_COMMAND}" -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:${target}> -DNAME=${target}
              -DSTAMP=${stamp} -P "${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake"
      DEPENDS ${target} "${PROJECT_SOURCE_DIR}/cmake/check_no_heap.cmake"
      COMMENT "no-heap check of ${target}" VERBATIM)
    add_custom_target(${target}_no_heap ALL DEPENDS "${stamp}")
  endforeach()
endfunction()
