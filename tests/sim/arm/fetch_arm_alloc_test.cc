// FetchArm::Step must not touch the heap in steady state. This binary replaces
// the global operator new (which Simbody's shared libraries resolve to as well) with a
// counting one and steps a grasp-and-lift — contact, friction anchors, weld and fingers all
// active — for 100 env steps after a warm-up.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "sim/arm/fetch_arm.h"
#include "sim/tools/scripted.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* Allocate(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return Allocate(size); }
void* operator new[](std::size_t size) { return Allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocations;
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace im3hrl::sim::arm {
namespace {

TEST(FetchArmAllocationTest, StepAllocatesNothingInSteadyState) {
  FetchArm arm;
  ArmState s = arm.Reset({{1.30, 0.70, 0}, {1.40, 0.85, 0}});
  tools::PickAndHoldController pick(arm.config(), 0, arm.cube_rest_height_m() + 0.1, 200);
  std::vector<Action> actions;
  for (int k = 0; k < 10; ++k) arm.Step(pick.Act(s.observation), s);  // warm-up
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) {
    const Action a = pick.Act(s.observation);
    arm.Step(a, s);
  }
  g_counting = false;
  std::cout << "heap allocations in 100 env steps (2000 physics steps): " << g_allocations << "\n";
  EXPECT_EQ(g_allocations.load(), 0);
  // The episode really exercised contact: the cube is in the hand, lifted.
  EXPECT_GT(s.observation.cubes[0].position_m[2], arm.cube_rest_height_m() + 0.05);
}

}  // namespace
}  // namespace im3hrl::sim::arm
