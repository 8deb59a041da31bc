#include "unfurl/core/allocator.hpp"

#include <malloc.h>

namespace unfurl {

void keep_freed_heap_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
}

}  // namespace unfurl
