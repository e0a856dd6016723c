#pragma once
// Paul's event queue (J. Comput. Phys. 221, 615, 2007), one pending event per disk:
// near-future events sit in a small indexed binary heap (the current time bucket), later ones in
// doubly linked time buckets of width dt (sorted only when their turn comes), events beyond the
// calendar's horizon in an overflow list. Insert/delete are O(1), pop is O(log k) for the few
// events k of one bucket: the cost per event does not grow with N (a binary heap's does).
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "vibrobed/huge_alloc.hpp"

namespace vibrobed {

class CalendarQueue {
 public:
  // Builds the queue from times[0..n) (all >= now). Bucket width and count follow from the mean
  // time to the next event so that a bucket holds a few events: deterministic in the inputs.
  void build(const double* times, std::int32_t n, double now) {
    n_ = n;
    e_.assign(n, Entry{});
    for (std::int32_t i = 0; i < n; ++i) e_[i].t = times[i];
    heap_.clear();
    double sum = 0.0;
    std::int64_t finite = 0;
    for (std::int32_t i = 0; i < n; ++i)
      if (std::isfinite(times[i])) { sum += times[i] - now; ++finite; }
    const double mean = finite > 0 ? sum / static_cast<double>(finite) : 1.0;
    // ~kPerBucket events per bucket; horizon ~ kHorizon mean event times.
    dt_ = mean > 0.0 ? mean * kPerBucket / static_cast<double>(n) : 1.0;
    if (!(dt_ > 0.0) || !std::isfinite(dt_)) dt_ = 1.0;
    inv_dt_ = 1.0 / dt_;
    std::int64_t want = static_cast<std::int64_t>(kHorizon * n / kPerBucket) + 2;
    nb_ = 16;
    while (nb_ < want && nb_ < (std::int64_t{1} << 26)) nb_ <<= 1;
    head_.assign(static_cast<std::size_t>(nb_), -1);
    overflow_ = -1;
    cur_ = bucket_of(now);
    if (cur_ == kFar) cur_ = 0;
    cycle_end_ = cur_ + nb_;
    for (std::int32_t i = 0; i < n; ++i) insert(i);
    settle();
  }

  double top_time() const { return heap_.empty() ? kInf : heap_[0].t; }
  std::int32_t top_id() const { return heap_.empty() ? 0 : heap_[0].id; }
  // Ids of the next few events of the current bucket (for prefetching); -1 if none.
  std::int32_t upcoming(std::size_t k) const { return k < heap_.size() ? heap_[k].id : -1; }
  std::int32_t size() const { return n_; }
  double time_of(std::int32_t id) const { return e_[id].t; }
  std::size_t bytes() const {
    return e_.capacity() * sizeof(Entry) + head_.capacity() * sizeof(std::int32_t) +
           heap_.capacity() * sizeof(Node);
  }

  void update(std::int32_t id, double t) {
    remove(id);
    e_[id].t = t;
    insert(id);
    settle();
  }

  // Each disk is in exactly one place, the heap is ordered, and the heap's top is the global min.
  bool consistent() const {
    std::vector<int> seen(n_, 0);
    double min_t = kInf;
    for (std::int32_t i = 0; i < n_; ++i) min_t = std::fmin(min_t, e_[i].t);
    for (std::size_t k = 0; k < heap_.size(); ++k) {
      if (e_[heap_[k].id].slot != static_cast<std::int32_t>(k) || e_[heap_[k].id].loc != kHeap) return false;
      if (heap_[k].t != e_[heap_[k].id].t) return false;
      if (k > 0 && less(heap_[k], heap_[(k - 1) / 2])) return false;
      ++seen[heap_[k].id];
    }
    for (std::int64_t b = 0; b < nb_; ++b)
      for (std::int32_t i = head_[b]; i >= 0; i = e_[i].next) { ++seen[i]; if (e_[i].loc != static_cast<std::int32_t>(b)) return false; }
    for (std::int32_t i = overflow_; i >= 0; i = e_[i].next) { ++seen[i]; if (e_[i].loc != kOver) return false; }
    for (std::int32_t i = 0; i < n_; ++i) if (seen[i] != 1) return false;
    return top_time() == min_t;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr std::int64_t kFar = std::numeric_limits<std::int64_t>::max();
  static constexpr std::int32_t kNone = -3, kHeap = -1, kOver = -2;
  static constexpr double kPerBucket = 4.0, kHorizon = 8.0;
  struct Node { double t; std::int32_t id; };
  static bool less(const Node& a, const Node& b) { return a.t < b.t || (a.t == b.t && a.id < b.id); }

  std::int64_t bucket_of(double t) const {
    const double q = t * inv_dt_;
    if (!(q < 9.0e18)) return kFar;
    return static_cast<std::int64_t>(std::floor(q));
  }

  void list_push(std::int32_t& head, std::int32_t id, std::int32_t loc) {
    e_[id].prev = -1;
    e_[id].next = head;
    if (head >= 0) e_[head].prev = id;
    head = id;
    e_[id].loc = loc;
  }
  void list_unlink(std::int32_t& head, std::int32_t id) {
    if (e_[id].prev >= 0) e_[e_[id].prev].next = e_[id].next; else head = e_[id].next;
    if (e_[id].next >= 0) e_[e_[id].next].prev = e_[id].prev;
  }

  void insert(std::int32_t id) {
    const std::int64_t k = bucket_of(e_[id].t);
    if (k <= cur_) heap_push(id);
    else if (k < cycle_end_) list_push(head_[k & (nb_ - 1)], id, static_cast<std::int32_t>(k & (nb_ - 1)));
    else list_push(overflow_, id, kOver);
  }
  void remove(std::int32_t id) {
    const std::int32_t l = e_[id].loc;
    if (l == kHeap) heap_erase(e_[id].slot);
    else if (l == kOver) list_unlink(overflow_, id);
    else if (l >= 0) list_unlink(head_[l], id);
    e_[id].loc = kNone;
  }

  // Make the heap hold the earliest events: advance through empty buckets, refill from overflow.
  void settle() {
    while (heap_.empty()) {
      if (++cur_ >= cycle_end_) {
        cycle_end_ = cur_ + nb_;
        if (!refill_from_overflow()) return;
      }
      const std::int64_t b = cur_ & (nb_ - 1);
      std::int32_t i = head_[b];
      head_[b] = -1;
      while (i >= 0) {
        const std::int32_t nx = e_[i].next;
        heap_push(i);
        i = nx;
      }
    }
  }
  // New cycle: move overflow events inside the horizon to buckets. If the cycle would be empty,
  // jump straight to the earliest overflow event. Returns false if nothing finite is pending.
  bool refill_from_overflow() {
    bool any_bucket = false;
    for (std::int64_t b = 0; b < nb_ && !any_bucket; ++b) any_bucket = head_[b] >= 0;
    if (!any_bucket) {
      std::int64_t kmin = kFar;
      for (std::int32_t i = overflow_; i >= 0; i = e_[i].next) kmin = std::min(kmin, bucket_of(e_[i].t));
      if (kmin == kFar) { --cur_; cycle_end_ = cur_ + 1; return false; }
      if (kmin > cur_) { cur_ = kmin; cycle_end_ = cur_ + nb_; }
    }
    std::int32_t i = overflow_;
    overflow_ = -1;
    while (i >= 0) {
      const std::int32_t nx = e_[i].next;
      const std::int64_t k = bucket_of(e_[i].t);
      if (k <= cur_) heap_push(i);
      else if (k < cycle_end_) list_push(head_[k & (nb_ - 1)], i, static_cast<std::int32_t>(k & (nb_ - 1)));
      else list_push(overflow_, i, kOver);
      i = nx;
    }
    return true;
  }

  void heap_place(std::size_t k, const Node& nd) { heap_[k] = nd; e_[nd.id].slot = static_cast<std::int32_t>(k); }
  void heap_push(std::int32_t id) {
    e_[id].loc = kHeap;
    heap_.push_back(Node{e_[id].t, id});
    sift_up(heap_.size() - 1);
  }
  void heap_erase(std::int32_t k) {
    const Node last = heap_.back();
    heap_.pop_back();
    if (static_cast<std::size_t>(k) == heap_.size()) return;
    heap_place(k, last);
    sift_up(k);
    sift_down(e_[last.id].slot);
  }
  void sift_up(std::size_t k) {
    const Node nd = heap_[k];
    while (k > 0) {
      const std::size_t p = (k - 1) >> 1;
      if (!less(nd, heap_[p])) break;
      heap_place(k, heap_[p]);
      k = p;
    }
    heap_place(k, nd);
  }
  void sift_down(std::size_t k) {
    const Node nd = heap_[k];
    const std::size_t n = heap_.size();
    for (;;) {
      std::size_t c = 2 * k + 1;
      if (c >= n) break;
      if (c + 1 < n && less(heap_[c + 1], heap_[c])) ++c;
      if (!less(heap_[c], nd)) break;
      heap_place(k, heap_[c]);
      k = c;
    }
    heap_place(k, nd);
  }

  std::int32_t n_ = 0;
  double dt_ = 1.0, inv_dt_ = 1.0;
  std::int64_t nb_ = 16, cur_ = 0, cycle_end_ = 16;
  template <class T>
  using Vec = std::vector<T, HugeAlloc<T>>;
  // Everything the queue knows about one disk in one 24-byte record (one cache line per access).
  struct Entry {
    double t = kInf;
    std::int32_t loc = kNone;  // bucket index, kHeap (slot valid) or kOver
    std::int32_t next = -1, prev = -1, slot = -1;
  };
  Vec<Entry> e_;
  Vec<std::int32_t> head_;
  std::int32_t overflow_ = -1;
  std::vector<Node> heap_;
};

}  // namespace vibrobed
