#pragma once
// Paul's event queue (J. Comput. Phys. 221, 615, 2007), one pending event per disk:
// near-future events sit in a small indexed binary heap (the current time bucket), later ones in
// singly linked time buckets of width dt (sorted only when their turn comes), events beyond the
// calendar's horizon in an overflow list. Bucket entries are deleted lazily: a disk's update only
// marks its old bucket node stale (the node is dropped when its bucket is reached), so an update
// touches the disk's own record and one bucket head, not its list neighbours. Insert/delete are
// O(1), pop is O(log k) for the few events k of one bucket: the cost per event does not grow
// with N (a binary heap's does). The pop order is (time, disk index): deterministic.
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
    d_.assign(n, Rec{});
    for (std::int32_t i = 0; i < n; ++i) d_[i].t = times[i];
    heap_.clear();
    nodes_.clear();
    free_ = -1;
    double sum = 0.0;
    std::int64_t finite = 0;
    for (std::int32_t i = 0; i < n; ++i)
      if (std::isfinite(times[i])) { sum += times[i] - now; ++finite; }
    const double mean = finite > 0 ? sum / static_cast<double>(finite) : 1.0;
    dt_ = mean > 0.0 ? mean * kPerBucket / static_cast<double>(n) : 1.0;
    if (!(dt_ > 0.0) || !std::isfinite(dt_)) dt_ = 1.0;
    inv_dt_ = 1.0 / dt_;
    const std::int64_t want = static_cast<std::int64_t>(kHorizon * n / kPerBucket) + 2;
    nb_ = 16;
    while (nb_ < want && nb_ < (std::int64_t{1} << 26)) nb_ <<= 1;
    head_.assign(static_cast<std::size_t>(nb_), -1);
    overflow_ = -1;
    cur_ = bucket_of(now);
    if (cur_ == kFar) cur_ = 0;
    cycle_end_ = cur_ + nb_;
    nodes_.reserve(static_cast<std::size_t>(n) + 16);
    for (std::int32_t i = 0; i < n; ++i) insert(i);
    settle();
  }

  double top_time() const { return heap_.empty() ? kInf : heap_[0].t; }
  std::int32_t top_id() const { return heap_.empty() ? 0 : heap_[0].id; }
  // Ids of the next few events of the current bucket (for prefetching); -1 if none.
  std::int32_t upcoming(std::size_t k) const { return k < heap_.size() ? heap_[k].id : -1; }
  std::int32_t size() const { return n_; }
  double time_of(std::int32_t id) const { return d_[id].t; }
  std::size_t bytes() const {
    return d_.capacity() * sizeof(Rec) + head_.capacity() * sizeof(std::int32_t) +
           heap_.capacity() * sizeof(HeapNode) + nodes_.capacity() * sizeof(ListNode);
  }

  void update(std::int32_t id, double t) {
    Rec& r = d_[id];
    if (r.slot >= 0) heap_erase(r.slot);
    r.node = -1;  // a bucket node, if any, is now stale
    r.t = t;
    insert(id);
    settle();
  }

  // Each disk is pending exactly once (heap or one live node), the heap is ordered and holds
  // the global minimum.
  bool consistent() const {
    std::vector<int> seen(n_, 0);
    double min_t = kInf;
    for (std::int32_t i = 0; i < n_; ++i) min_t = std::fmin(min_t, d_[i].t);
    for (std::size_t k = 0; k < heap_.size(); ++k) {
      const HeapNode& h = heap_[k];
      if (d_[h.id].slot != static_cast<std::int32_t>(k) || h.t != d_[h.id].t) return false;
      if (k > 0 && less(h, heap_[(k - 1) / 2])) return false;
      ++seen[h.id];
    }
    auto walk = [&](std::int32_t m) {
      for (; m >= 0; m = nodes_[m].next)
        if (d_[nodes_[m].id].node == m) ++seen[nodes_[m].id];
    };
    for (std::int64_t b = 0; b < nb_; ++b) walk(head_[b]);
    walk(overflow_);
    for (std::int32_t i = 0; i < n_; ++i) {
      if (seen[i] != 1) return false;
      if ((d_[i].slot >= 0) == (d_[i].node >= 0)) return false;
    }
    return top_time() == min_t;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr std::int64_t kFar = std::numeric_limits<std::int64_t>::max();
  static constexpr double kPerBucket = 4.0, kHorizon = 8.0;
  struct HeapNode { double t; std::int32_t id; };
  struct ListNode { std::int32_t id, next; };
  // Everything the queue keeps per disk, in one 16-byte record.
  struct Rec {
    double t = kInf;
    std::int32_t slot = -1;  // index in the heap, or -1
    std::int32_t node = -1;  // live bucket/overflow node, or -1
  };
  static bool less(const HeapNode& a, const HeapNode& b) { return a.t < b.t || (a.t == b.t && a.id < b.id); }

  std::int64_t bucket_of(double t) const {
    const double q = t * inv_dt_;
    if (!(q < 9.0e18)) return kFar;
    return static_cast<std::int64_t>(std::floor(q));
  }

  std::int32_t new_node(std::int32_t id, std::int32_t next) {
    std::int32_t m;
    if (free_ >= 0) {
      m = free_;
      free_ = nodes_[m].next;
      nodes_[m] = ListNode{id, next};
    } else {
      m = static_cast<std::int32_t>(nodes_.size());
      nodes_.push_back(ListNode{id, next});
    }
    return m;
  }
  void free_node(std::int32_t m) {
    nodes_[m].next = free_;
    free_ = m;
  }
  void list_push(std::int32_t& head, std::int32_t id) {
    const std::int32_t m = new_node(id, head);
    head = m;
    d_[id].node = m;
  }

  void insert(std::int32_t id) {
    const std::int64_t k = bucket_of(d_[id].t);
    if (k <= cur_) heap_push(id);
    else if (k < cycle_end_) list_push(head_[k & (nb_ - 1)], id);
    else list_push(overflow_, id);
  }

  // Make the heap hold the earliest events: advance through empty buckets, refill from overflow.
  void settle() {
    while (heap_.empty()) {
      if (++cur_ >= cycle_end_) {
        cycle_end_ = cur_ + nb_;
        if (!refill_from_overflow()) return;
      }
      const std::int64_t b = cur_ & (nb_ - 1);
      std::int32_t m = head_[b];
      head_[b] = -1;
      while (m >= 0) {
        const std::int32_t nx = nodes_[m].next;
        const std::int32_t id = nodes_[m].id;
        if (d_[id].node == m) {  // live
          d_[id].node = -1;
          heap_push(id);
        }
        free_node(m);
        m = nx;
      }
    }
  }
  // New cycle (all buckets are empty now): move overflow events inside the new horizon to
  // buckets; if there are none, jump to the earliest one. False if nothing finite is pending.
  bool refill_from_overflow() {
    std::int64_t kmin = kFar;
    for (std::int32_t m = overflow_; m >= 0; m = nodes_[m].next)
      if (d_[nodes_[m].id].node == m) kmin = std::min(kmin, bucket_of(d_[nodes_[m].id].t));
    if (kmin == kFar) { --cur_; cycle_end_ = cur_ + 1; return false; }
    if (kmin > cur_) { cur_ = kmin; cycle_end_ = cur_ + nb_; }
    std::int32_t m = overflow_;
    overflow_ = -1;
    while (m >= 0) {
      const std::int32_t nx = nodes_[m].next;
      const std::int32_t id = nodes_[m].id;
      if (d_[id].node == m) {
        d_[id].node = -1;
        insert(id);
      }
      free_node(m);
      m = nx;
    }
    return true;
  }

  void heap_place(std::size_t k, const HeapNode& nd) { heap_[k] = nd; d_[nd.id].slot = static_cast<std::int32_t>(k); }
  void heap_push(std::int32_t id) {
    heap_.push_back(HeapNode{d_[id].t, id});
    sift_up(heap_.size() - 1);
  }
  void heap_erase(std::int32_t k) {
    const HeapNode gone = heap_[k];
    const HeapNode last = heap_.back();
    heap_.pop_back();
    d_[gone.id].slot = -1;
    if (static_cast<std::size_t>(k) == heap_.size()) return;
    heap_place(k, last);
    sift_up(k);
    sift_down(d_[last.id].slot);
  }
  void sift_up(std::size_t k) {
    const HeapNode nd = heap_[k];
    while (k > 0) {
      const std::size_t p = (k - 1) >> 1;
      if (!less(nd, heap_[p])) break;
      heap_place(k, heap_[p]);
      k = p;
    }
    heap_place(k, nd);
  }
  void sift_down(std::size_t k) {
    const HeapNode nd = heap_[k];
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

  template <class T>
  using Vec = std::vector<T, HugeAlloc<T>>;
  std::int32_t n_ = 0;
  double dt_ = 1.0, inv_dt_ = 1.0;
  std::int64_t nb_ = 16, cur_ = 0, cycle_end_ = 16;
  Vec<Rec> d_;
  Vec<std::int32_t> head_;
  Vec<ListNode> nodes_;
  std::int32_t free_ = -1, overflow_ = -1;
  std::vector<HeapNode> heap_;
};

}  // namespace vibrobed
