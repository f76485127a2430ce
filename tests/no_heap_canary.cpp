// Deliberately allocates: the library built from this file must be refused by
// cmake/check_no_heap.cmake (ctest no_heap_check_refuses_new). Linked into nothing.
int* emb_no_heap_canary_allocates() { return new int(42); }
