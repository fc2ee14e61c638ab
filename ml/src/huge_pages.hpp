#pragma once
// Internal: transparent huge pages for a forest's large arrays. They are written once, page
// by page, right after allocation, and with 4 KiB pages the page faults alone cost a third
// of a fit on some virtual machines; with THP in "madvise" mode (the Debian default) a hint
// makes them 2 MiB pages. Contents and results are unchanged; no effect off Linux, where
// THP is off, or for arrays under 4 MiB.
#include <cstddef>
#include <cstdint>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace drilos::ml::detail {

inline void advise_huge_pages(const void* p, std::size_t bytes) {
#ifdef __linux__
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (p == nullptr || bytes < 2 * kHuge) return;
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t b = (at + kHuge - 1) & ~(kHuge - 1), e = (at + bytes) & ~(kHuge - 1);
  if (e > b) (void)madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);  // a hint: failure is harmless
#else
  (void)p, (void)bytes;
#endif
}

// v emptied, with capacity for n elements hinted as huge pages, before anything touches them.
template <class T>
void clear_and_reserve_huge(std::vector<T>& v, std::size_t n) {
  v.clear();
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
}

}  // namespace drilos::ml::detail
