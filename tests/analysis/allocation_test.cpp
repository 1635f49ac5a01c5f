// The bootstrap allocates nothing per refit: its allocations (result vectors, one sample buffer
// and refitter per thread, the threads) do not grow with its number of samples. Counted by
// replacing the global operator new, so not in the sanitizer build, whose allocator is its own.
#ifndef BALLISTIC_SANITIZED

#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "ballistic/analysis/bootstrap.h"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace ballistic::analysis;

long allocations_of_bootstrap(int samples, int threads) {
  const Data d = Data::grouped({0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6}, {15, 17, 21, 25, 28, 29, 30}, {30, 30, 30, 30, 30, 30, 30});
  const FitOptions o;
  const FitResult r = fit(d, o);
  BootstrapOptions b;
  b.samples = samples;
  b.threads = threads;
  const long before = allocations.load();
  const BootstrapResult br = bootstrap(d, o, r, b);
  const long during = allocations.load() - before;
  EXPECT_GT(br.used, samples * 9 / 10);
  return during;
}

}  // namespace

TEST(Bootstrap, AllocatesNothingPerRefit) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    const long hundred = allocations_of_bootstrap(100, threads), thousand = allocations_of_bootstrap(1000, threads);
    EXPECT_GT(hundred, 0);  // the counter counts
    EXPECT_EQ(thousand, hundred);
  }
}

#endif  // BALLISTIC_SANITIZED
