// The command line's global operator new: a large block (4 MiB and more) asks the kernel for
// transparent huge pages (madvise MADV_HUGEPAGE; Debian's default THP mode is "madvise").
//
// Why: every fresh page a process touches is a page fault and a page the kernel clears first.
// On the project's machines (virtual, 2 cores) that costs about 1 ns a byte, and a 10^6-link
// chain touches some 1.7 GB on its way to its first acceleration analysis: a third of the run
// went to page faults (perf: clear_page_erms), in 4 KiB pages. A 2 MiB page is one fault where
// there were 512, and the clearing is faster too. docs/performance.md, "Loading large models"
// (session 14), has the figures. The blocks come from malloc as before (mapped by themselves or
// from the heap, as glibc decides), and only the 2 MiB-aligned inside of one is advised, so a
// block takes no more memory than it did while it lives. The advice stays on its address range
// after it is freed: smaller blocks malloc later puts there may sit on huge pages too (the peak
// of the 10^6-link run was measured with this: 973 MiB). Where THP is off, madvise does nothing.
// (No new-handler is called before bad_alloc: the project sets none.)
//
// Only the program: the library (and Python, which has its own allocator) is left as it is.
#include <cstdint>
#include <cstdlib>
#include <new>
#include <sys/mman.h>

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kAdviseFrom = 2 * kHugePage;

void adviseHugePages(void* p, std::size_t n) {
  const auto begin = reinterpret_cast<std::uintptr_t>(p);
  const auto first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const auto last = (begin + n) & ~(kHugePage - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);  // advice: failure is harmless
}
}  // namespace

// (the array, nothrow and sized forms of libstdc++ call these two)
void* operator new(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  if (n >= kAdviseFrom) adviseHugePages(p, n);
  return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
