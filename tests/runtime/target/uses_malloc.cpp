// Must NOT link into a firmware image (check_malloc_link_fails.cmake): it needs a heap.
#include <stdlib.h>

void* volatile g_sink;  // a volatile pointer: the allocation cannot be optimised away

extern "C" void Reset_Handler() {
  g_sink = malloc(16);
  for (;;) {
  }
}
