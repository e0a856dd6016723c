#pragma once
// Indexed binary min-heap holding exactly one pending event time per disk.
// Updating a disk's time is O(log N) in place: no allocation, no stale copies in the heap
// (stale *contents* are detected lazily by collision counters, see engine.hpp).
#include <cstdint>
#include <vector>

namespace vibrobed {

class EventQueue {
 public:
  void reset(std::int32_t n) {
    heap_.resize(static_cast<std::size_t>(n));
    slot_.resize(static_cast<std::size_t>(n));
    size_ = 0;
  }
  // Builds the heap from times[0..n) in O(n), ties resolved by index: deterministic.
  void build(const double* times, std::int32_t n, double /*now*/ = 0.0) {
    reset(n);
    for (std::int32_t i = 0; i < n; ++i) {
      heap_[i] = Node{times[i], i};
      slot_[i] = i;
    }
    size_ = n;
    for (std::int32_t k = n / 2 - 1; k >= 0; --k) sift_down(k);
  }
  double top_time() const { return heap_[0].t; }
  std::int32_t top_id() const { return heap_[0].id; }
  std::int32_t upcoming(std::int32_t k) const { return k < size_ ? heap_[k].id : -1; }
  std::int32_t size() const { return size_; }
  void prefetch(std::int32_t id) const { __builtin_prefetch(&slot_[id]); }
  double time_of(std::int32_t id) const { return heap_[slot_[id]].t; }
  std::size_t bytes() const { return heap_.capacity() * sizeof(Node) + slot_.capacity() * sizeof(std::int32_t); }

  void update(std::int32_t id, double t) {
    const std::int32_t k = slot_[id];
    const double old = heap_[k].t;
    heap_[k].t = t;
    if (t < old) sift_up(k); else sift_down(k);
  }
  // Heap property holds everywhere and slot_ inverts heap_: used by the invariant checker.
  bool consistent() const {
    for (std::int32_t k = 0; k < size_; ++k) {
      if (slot_[heap_[k].id] != k) return false;
      if (k > 0 && less(heap_[k], heap_[(k - 1) / 2])) return false;
    }
    return true;
  }

 private:
  struct Node { double t; std::int32_t id; };
  // Ties broken by id so that the order never depends on the history of the heap's layout
  // beyond the (deterministic) sequence of operations.
  static bool less(const Node& a, const Node& b) { return a.t < b.t || (a.t == b.t && a.id < b.id); }
  void place(std::int32_t k, const Node& n) { heap_[k] = n; slot_[n.id] = k; }
  void sift_up(std::int32_t k) {
    const Node n = heap_[k];
    while (k > 0) {
      const std::int32_t p = (k - 1) >> 1;
      if (!less(n, heap_[p])) break;
      place(k, heap_[p]);
      k = p;
    }
    place(k, n);
  }
  void sift_down(std::int32_t k) {
    const Node n = heap_[k];
    for (;;) {
      std::int32_t c = 2 * k + 1;
      if (c >= size_) break;
      if (c + 1 < size_ && less(heap_[c + 1], heap_[c])) ++c;
      if (!less(heap_[c], n)) break;
      place(k, heap_[c]);
      k = c;
    }
    place(k, n);
  }
  std::vector<Node> heap_;
  std::vector<std::int32_t> slot_;
  std::int32_t size_ = 0;
};

}  // namespace vibrobed
