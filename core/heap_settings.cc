#include "core/heap_settings.h"

#include <malloc.h>

namespace robotd {

void KeepImageBuffersInHeap() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

}  // namespace robotd
