#include "semap/base/chunked.hpp"

#include <sys/mman.h>

namespace semap {

void AdviseHugePages(void* p, size_t bytes) {
#ifdef MADV_HUGEPAGE
  madvise(p, bytes, MADV_HUGEPAGE);
#else
  (void)p, (void)bytes;
#endif
}

}  // namespace semap
