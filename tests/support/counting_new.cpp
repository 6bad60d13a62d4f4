// The replacement global operator new of counting_new.hpp. Every form, the nothrow ones
// included (Catch2 allocates with them), pairs with malloc/free: a sanitizer build reports
// a new/free mismatch otherwise. Counting is always on; a scope reads the difference, so
// an allocation by Catch2 between two scopes cannot leak into a test's figure.
#include "counting_new.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return operator new(n, t);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace tcestd::test {

AllocationScope::AllocationScope() : start_(g_allocations.load()) {}
AllocationScope::~AllocationScope() = default;
long AllocationScope::count() const {
  return g_allocations.load() - start_;
}

}  // namespace tcestd::test

namespace tcestd::test {
bool allocation_counting_active() {
  AllocationScope scope;
  void* p = ::operator new(16);  // a direct call: not elidable as a new-expression is
  ::operator delete(p);
  return scope.count() == 1;
}
}  // namespace tcestd::test
