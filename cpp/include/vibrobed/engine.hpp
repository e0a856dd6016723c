#pragma once
// Event-driven engine for hard disks: the periodic `box` and the vibrated `bed` from one event loop.
//
// Design (see docs/engine.md):
// - Local clocks: each Disk is advanced only when an event touches it.
// - One pending event per disk in an indexed binary heap (EventQueue). A disk's plan keeps its best
//   pair candidate, its cell-crossing time and its wall (floor/lid) time separately, so a crossing
//   only has to look at the newly adjacent row/column of cells.
// - Lazy invalidation: a pair candidate records its partner's collision count; if the count has
//   changed when the event is popped, the disk is simply re-predicted (a "check" event).
// - Gravity acts in free flight; relative pair motion stays linear; y crossings are parabola roots.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "vibrobed/calendar_queue.hpp"
#include "vibrobed/event_queue.hpp"
#include "vibrobed/huge_alloc.hpp"
#include "vibrobed/kinematics.hpp"

#include "vibrobed/floor.hpp"

namespace vibrobed {

enum class Geometry : std::uint8_t { Box, Bed };
enum class EventKind : std::uint8_t { None = 0, Pair = 1, Cross = 2, Floor = 3, Lid = 4 };

// Raised when a run collapses (simulated time stops advancing, event rate explodes).
class SimulationStuck : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EngineConfig {
  Geometry geometry = Geometry::Box;
  double width = 0.0;        // Lx (periodic)
  double height = 0.0;       // box: Ly (periodic); bed: height covered by the cell grid (above: top row)
  double g = 0.0;            // gravity (bed only)
  double e = 1.0;            // pair restitution
  double e_wall = 1.0;       // floor restitution
  double tc = 0.0;           // TC model: a collision within tc of a disk's previous one is elastic
  bool lid = false;          // bed: static elastic lid at y = lid_height
  double lid_height = 0.0;
  FloorMotion floor{};       // bed only
  double cell_factor = 1.0;  // cell side >= cell_factor * (largest diameter)
  // Collapse guards: stop with SimulationStuck instead of hanging.
  double max_event_rate = 1e9;       // events per disk per unit simulated time
  std::uint64_t guard_window = 1u << 22;  // events between guard checks
};

struct Counters {
  std::uint64_t pair = 0, floor = 0, lid = 0, cross = 0, check = 0, events = 0;
};

// Cumulative accumulators; observables over a window are differences of two snapshots.
struct Accumulators {
  double virial = 0.0;             // sum over pair collisions of r_ij . dp_i
  double kinetic_integral = 0.0;   // integral of the kinetic energy over time (box: gives <T>)
  double energy_lost_pairs = 0.0;
  double energy_in_floor = 0.0;    // work done by the floor on the disks
  double energy_lost_floor = 0.0;
  double floor_impulse = 0.0;      // total upward momentum given by the floor (time average: weight)
};

// Everything needed to continue a run bit for bit (taken at a synchronisation point).
struct EngineState {
  double time = 0.0;
  std::vector<double> x, y, vx, vy, last_collision;
  std::vector<std::uint32_t> count;
  Counters counters;
  Accumulators acc;
};

class Engine {
 public:
  Engine(const EngineConfig& cfg, const std::vector<double>& x, const std::vector<double>& y,
         const std::vector<double>& vx, const std::vector<double>& vy,
         const std::vector<double>& r);
  // The event queue points into plans_: a copy would share it; a move keeps the buffer.
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;
  Engine(Engine&&) = default;
  Engine& operator=(Engine&&) = default;

  // Runs all events with time <= t and sets the clock to t. With sync (the default) every disk
  // is then advanced to t and the queue rebuilt: a restart point. Without, disks keep their
  // local clocks (observables still extrapolate to t): cheaper sampling, not a restart point.
  void run_until(double t, bool sync = true);
  // Executes exactly one event (tests, debugging): (kind, time, disk id, partner id or -1);
  // kind 0 is a stale check, 1 pair, 2 crossing, 3 floor, 4 lid.
  std::tuple<int, double, std::int32_t, std::int32_t> step();
  // Runs until `n` more pair collisions happened, then synchronises at the last event time.
  void run_collisions(std::uint64_t n);

  // Advances every disk to the current time, recomputes cells from positions and rebuilds every
  // prediction and the heap in index order: a deterministic function of the state.
  void synchronize();

  EngineState get_state() const;   // requires a synchronised engine (after run_*)
  void set_state(const EngineState& s);

  // Observables at the current time (disks extrapolated without modifying the state).
  std::int32_t size() const { return n_; }
  double time() const { return now_; }
  const EngineConfig& config() const { return cfg_; }
  void positions(double* x, double* y) const;
  void velocities(double* vx, double* vy) const;
  void radii(double* r) const;
  double kinetic_energy() const;
  double potential_energy() const;  // g * sum y
  void momentum(double* px, double* py) const;
  const Counters& counters() const { return counters_; }
  const Accumulators& accumulators() const { return acc_; }
  double floor_height() const;
  std::int32_t cells_x() const { return nx_; }
  std::int32_t cells_y() const { return ny_; }
  std::size_t bytes() const;

  // Invariants: no overlap beyond `tol` (relative to contact distance), every disk inside its
  // cell (to `tol` in length units), local clocks <= now, heap consistent and holding each
  // disk's planned time >= now. Returns a list of violations (empty when all hold).
  std::vector<std::string> check_invariants(double tol) const;

 private:
  struct alignas(64) Plan {
    double t_pair = kNever, t_cross = kNever, t_wall = kNever;
    double last_collision = -kNever;  // TC model: time of this disk's previous collision
    std::int32_t partner = -1;
    std::uint32_t partner_count = 0;
    std::uint8_t cross_dir = 0;  // 0:+x 1:-x 2:+y 3:-y
    EventKind wall_kind = EventKind::None;
    EventKind next = EventKind::None;
#ifndef VIBROBED_BINARY_HEAP
    CalendarQueue::Rec queue;  // the event queue's record of this disk: same cache line
#endif
  };
#ifndef VIBROBED_BINARY_HEAP
  static_assert(sizeof(Plan) == 64, "a plan with its queue record is one cache line");
#endif

  // tol: relative slack for contacts (0 for user input; round-off slack for saved states).
  void validate_and_build(const std::vector<double>& x, const std::vector<double>& y,
                          const std::vector<double>& vx, const std::vector<double>& vy,
                          const std::vector<double>& r, double tol = 0.0);
  void setup_grid();
  int cell_x_of(double x) const;
  int cell_y_of(double y) const;
  double row_lo(int cy) const;
  double row_hi(int cy) const;
  // Cells are numbered in 4 x 4 tiles so that a 3 x 3 neighbourhood spans few memory regions
  // (the storage order of the disks follows this numbering, see sort_by_cell).
  int cell_index(int cx, int cy) const {
    return (((cy >> 2) * tiles_x_ + (cx >> 2)) << 4) | ((cy & 3) << 2) | (cx & 3);
  }
  double col_lo(int cx) const { return cx * hx_; }
  double col_hi(int cx) const { return cx == nx_ - 1 ? cfg_.width : (cx + 1) * hx_; }
  void cell_insert(std::int32_t i, int cx, int cy);
  void cell_remove(std::int32_t i, int c);
  void rebuild_cells();
  void sort_by_cell();

  void predict_full(std::int32_t i);
  void predict_after_crossing(std::int32_t i, int dir);
  void scan_cell(std::int32_t i, int ncx, int ncy, Plan& p) const;
  void crossing_time(std::int32_t i, Plan& p) const;
  void wall_time(std::int32_t i, Plan& p) const;
  static double choose_next(Plan& p);
  void schedule(std::int32_t i);

  template <bool kUntilTime>
  void loop(double t_stop, std::uint64_t pair_target);
  EventKind process_next();
  void guard_check();
  struct LastEvent { EventKind kind; std::int32_t i, j; };
  LastEvent last_event_{EventKind::None, -1, -1};
  void do_pair(std::int32_t i, std::int32_t j);
  void do_cross(std::int32_t i, int dir);
  void do_floor(std::int32_t i);
  void do_lid(std::int32_t i);
  [[noreturn]] void stuck(const std::string& why) const;

  EngineConfig cfg_;
  std::int32_t n_ = 0;
  double now_ = 0.0;
  std::vector<Disk, HugeAlloc<Disk>> disks_;
  std::vector<Plan, HugeAlloc<Plan>> plans_;
  std::vector<std::int32_t> id_;  // original id of the disk stored at each slot
#ifdef VIBROBED_BINARY_HEAP
  EventQueue queue_;
#else
  CalendarQueue queue_;
#endif
  // cell grid: singly linked lists, head per cell
  int nx_ = 0, ny_ = 0, tiles_x_ = 0;
  double hx_ = 0.0, hy_ = 0.0, y1_ = 0.0;  // bed: row 0 is (-inf, y1), row k >= 1 starts at y1+(k-1)hy
  double r_max_ = 0.0;
  std::vector<std::int32_t, HugeAlloc<std::int32_t>> head_;  // first disk of each cell list
  Counters counters_;
  Accumulators acc_;
  double kinetic_ = 0.0;  // tracked incrementally between synchronisations (box observables)
  double t_last_pair_ = 0.0;
  // guard
  std::uint64_t guard_events_ = 0;
  double guard_time_ = 0.0;
};

const char* engine_version();

}  // namespace vibrobed
