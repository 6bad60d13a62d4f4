// Heap-allocation counting for the "no allocation in step()" tests. Linking
// counting_new.cpp into a test program replaces the global operator new (every form) with
// one that counts while a scope is armed; the test asserts the count did not move.
#pragma once

namespace tcestd::test {

// Counts the operator-new calls made while it is alive (one at a time per program).
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  // Allocations since construction.
  long count() const;

 private:
  long start_;
};

}  // namespace tcestd::test

namespace tcestd::test {
// True when the replacement above is linked in and counts: a test asserting "no allocation"
// checks this first, so a build that lost the replacement fails instead of passing vacuously.
bool allocation_counting_active();
}  // namespace tcestd::test
