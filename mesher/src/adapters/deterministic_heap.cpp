// Replacement of the global operator new/delete that serves the DeterministicHeap scopes
// (see deterministic_heap.h); outside a scope they are malloc and free.
#include "deterministic_heap.h"

#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace hexmag::detail {
namespace {

// One arena at a time (scopes do not nest).  Blocks carry a 16-byte header with their size
// class; freed blocks go to intrusive LIFO lists per class, so reuse is deterministic too.
constexpr std::size_t kHeader = 16;
constexpr std::size_t kReserve = std::size_t(64) << 30;  // virtual; pages are touched on use
constexpr int kSmallClasses = 256;                       // 16 .. 4096 bytes in steps of 16
constexpr int kClasses = kSmallClasses + 48;             // then powers of two

struct Arena {
  char* base = nullptr;
  char* top = nullptr;
  char* end = nullptr;
  void* free_list[kClasses] = {};
};

Arena g_arena;
thread_local bool t_active = false;

int size_class(std::size_t n, std::size_t* rounded) {
  if (n == 0) n = 1;
  if (n <= 4096) {
    *rounded = (n + 15) & ~std::size_t(15);
    return static_cast<int>(*rounded / 16) - 1;
  }
  int k = 13;
  while ((std::size_t(1) << k) < n) ++k;
  *rounded = std::size_t(1) << k;
  return kSmallClasses + (k - 13);
}

bool in_arena(const void* p) {
  return g_arena.base && p >= g_arena.base && p < g_arena.end;
}

void* arena_alloc(std::size_t n) {
  std::size_t rounded = 0;
  const int c = size_class(n, &rounded);
  if (c >= kClasses) return nullptr;
  if (void* p = g_arena.free_list[c]) {
    g_arena.free_list[c] = *static_cast<void**>(p);
    return p;
  }
  if (static_cast<std::size_t>(g_arena.end - g_arena.top) < rounded + kHeader) return nullptr;
  char* block = g_arena.top;
  g_arena.top += rounded + kHeader;
  *reinterpret_cast<std::int64_t*>(block) = c;
  return block + kHeader;
}

void arena_free(void* p) {
  const int c = static_cast<int>(*reinterpret_cast<std::int64_t*>(static_cast<char*>(p) - kHeader));
  *static_cast<void**>(p) = g_arena.free_list[c];
  g_arena.free_list[c] = p;
}

void* allocate(std::size_t n) {
  if (t_active)
    if (void* p = arena_alloc(n)) return p;
  return std::malloc(n == 0 ? 1 : n);
}

void release(void* p) noexcept {
  if (!p) return;
  if (in_arena(p)) {
    arena_free(p);
    return;
  }
  std::free(p);
}

}  // namespace

DeterministicHeap::DeterministicHeap() {
  void* m = mmap(nullptr, kReserve, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (m == MAP_FAILED) throw std::bad_alloc();
  g_arena = Arena{};
  g_arena.base = g_arena.top = static_cast<char*>(m);
  g_arena.end = g_arena.base + kReserve;
  t_active = true;
}

DeterministicHeap::~DeterministicHeap() {
  t_active = false;
  munmap(g_arena.base, kReserve);
  g_arena = Arena{};
}

void DeterministicHeap::pause() { t_active = false; }
void DeterministicHeap::resume() { t_active = true; }
std::size_t DeterministicHeap::bytes_used() const { return static_cast<std::size_t>(g_arena.top - g_arena.base); }

}  // namespace hexmag::detail

// The replaceable allocation functions ([new.delete.single], [new.delete.array]).  The aligned
// forms stay libstdc++'s own: they never see the arena.
void* operator new(std::size_t n) {
  if (void* p = hexmag::detail::allocate(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return hexmag::detail::allocate(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return hexmag::detail::allocate(n); }
void operator delete(void* p) noexcept { hexmag::detail::release(p); }
void operator delete[](void* p) noexcept { hexmag::detail::release(p); }
void operator delete(void* p, std::size_t) noexcept { hexmag::detail::release(p); }
void operator delete[](void* p, std::size_t) noexcept { hexmag::detail::release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { hexmag::detail::release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { hexmag::detail::release(p); }
