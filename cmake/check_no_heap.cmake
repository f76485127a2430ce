# cmake -DNM=<nm> -DARCHIVE=<lib.a> -DNAME=<target> [-DSTAMP=<file>] -P check_no_heap.cmake
# Fails when an object of ARCHIVE references the heap, exceptions or iostreams: operator new or
# delete (any form), malloc/calloc/realloc/free, __cxa_throw / __cxa_allocate_exception, std::cout /
# std::cerr. The portable components (controller/, supervisor/, node/, can/) must run on a
# microcontroller without a heap (issue 13 item 1).
execute_process(COMMAND "${NM}" -u "${ARCHIVE}" OUTPUT_VARIABLE syms RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "no-heap check: ${NM} -u ${ARCHIVE} failed: ${err}")
endif()
string(REPLACE "\n" ";" lines "${syms}")
set(bad "")
foreach(line IN LISTS lines)
  string(STRIP "${line}" line)
  string(REGEX REPLACE "^U +" "" sym "${line}")
  if(sym MATCHES "^(_Zn[wa]|_Zd[la]|malloc$|calloc$|realloc$|free$|__cxa_throw$|__cxa_allocate_exception$|_ZSt4cout$|_ZSt4cerr$)")
    list(APPEND bad "${sym}")
  endif()
endforeach()
if(bad)
  list(REMOVE_DUPLICATES bad)
  list(JOIN bad ", " bad_text)
  message(FATAL_ERROR "no-heap check: ${NAME} (${ARCHIVE}) references ${bad_text}: no heap, no exceptions, no iostream in the portable node")
endif()
if(STAMP)
  file(TOUCH "${STAMP}")
endif()
