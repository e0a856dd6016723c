#include "vibrobed/engine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace vibrobed {


namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
}  // namespace

Engine::Engine(const EngineConfig& cfg, const std::vector<double>& x, const std::vector<double>& y,
               const std::vector<double>& vx, const std::vector<double>& vy,
               const std::vector<double>& r)
    : cfg_(cfg) {
  validate_and_build(x, y, vx, vy, r);
}

void Engine::validate_and_build(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& vx, const std::vector<double>& vy,
                                const std::vector<double>& r, double tol) {
  const std::size_t n = x.size();
  if (n == 0) throw std::invalid_argument("n_disks: need at least one disk");
  if (y.size() != n || vx.size() != n || vy.size() != n || r.size() != n)
    throw std::invalid_argument("positions, velocities and radii must all have n_disks entries");
  if (n > static_cast<std::size_t>(INT32_MAX / 2)) throw std::invalid_argument("n_disks: too many disks");
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  need(std::isfinite(cfg_.width) && cfg_.width > 0.0, "width: must be finite and > 0");
  need(std::isfinite(cfg_.height) && cfg_.height > 0.0, "height: must be finite and > 0");
  need(std::isfinite(cfg_.e) && cfg_.e > 0.0 && cfg_.e <= 1.0, "e: must be in (0, 1]");
  need(std::isfinite(cfg_.e_wall) && cfg_.e_wall >= 0.0 && cfg_.e_wall <= 1.0, "e_wall: must be in [0, 1]");
  need(std::isfinite(cfg_.tc) && cfg_.tc >= 0.0, "tc: must be finite and >= 0");
  need(std::isfinite(cfg_.g) && cfg_.g >= 0.0, "g: must be finite and >= 0");
  need(cfg_.cell_factor >= 1.0 && std::isfinite(cfg_.cell_factor), "cell_factor: must be >= 1");
  if (cfg_.geometry == Geometry::Box) need(cfg_.g == 0.0, "g: a box has no gravity (g must be 0)");
  if (cfg_.geometry == Geometry::Bed) {
    need(std::isfinite(cfg_.floor.A) && cfg_.floor.A >= 0.0, "amplitude: must be finite and >= 0");
    need(std::isfinite(cfg_.floor.U0) && cfg_.floor.U0 >= 0.0, "U0: must be finite and >= 0");
    need(cfg_.g > 0.0, "g: a bed needs gravity g > 0");
  }
  n_ = static_cast<std::int32_t>(n);
  disks_.resize(n);
  plans_.assign(n, Plan{});
  id_.resize(n);
  for (std::size_t i = 0; i < n; ++i) id_[i] = static_cast<std::int32_t>(i);
  r_max_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    // Messages are built only on failure (this loop runs over every disk).
    const auto id = [i] { return "disk " + std::to_string(i); };
    if (!(std::isfinite(x[i]) && std::isfinite(y[i]))) need(false, "positions: " + id() + " has a non-finite position");
    if (!(std::isfinite(vx[i]) && std::isfinite(vy[i]))) need(false, "velocities: " + id() + " has a non-finite velocity");
    if (!(std::isfinite(r[i]) && r[i] > 0.0)) need(false, "radii: " + id() + " needs a finite radius > 0");
    if (!(x[i] >= 0.0 && x[i] < cfg_.width))
      need(false, "positions: " + id() + " has x = " + fmt(x[i]) + " outside [0, width = " + fmt(cfg_.width) + ")");
    if (cfg_.geometry == Geometry::Box) {
      if (!(y[i] >= 0.0 && y[i] < cfg_.height))
        need(false, "positions: " + id() + " has y = " + fmt(y[i]) + " outside [0, height = " + fmt(cfg_.height) + ")");
    } else {
      const double yw = cfg_.floor.height(now_);
      if (!(y[i] - r[i] >= yw - tol * r[i])) need(false, "positions: " + id() + " at y = " + fmt(y[i]) + " is below the floor surface");
      if (cfg_.lid && !(y[i] + r[i] <= cfg_.lid_height + tol * r[i])) need(false, "positions: " + id() + " is above the lid");
    }
    disks_[i] = Disk{x[i], y[i], vx[i], vy[i], now_, r[i], 0u, -1, -1, -1};
    r_max_ = std::max(r_max_, r[i]);
  }
  if (cfg_.geometry == Geometry::Bed && cfg_.lid) {
    need(std::isfinite(cfg_.lid_height) && cfg_.lid_height > cfg_.floor.A + 2.0 * r_max_,
         "lid_height: must lie above the highest floor position plus one diameter");
  }
  setup_grid();
  rebuild_cells();
  // Overlap check at start-up (names the first offending pair).
  for (std::int32_t i = 0; i < n_; ++i) {
    const Disk& a = disks_[i];
    const int cx = a.cx, cy = a.cy;
    for (int dy = -1; dy <= 1; ++dy) {
      int ncy = cy + dy;
      double sy = 0.0;
      if (cfg_.geometry == Geometry::Box) {
        if (ncy < 0) { ncy += ny_; sy = -cfg_.height; }
        else if (ncy >= ny_) { ncy -= ny_; sy = cfg_.height; }
      } else if (ncy < 0 || ncy >= ny_) {
        continue;
      }
      for (int dx = -1; dx <= 1; ++dx) {
        int ncx = cx + dx;
        double sx = 0.0;
        if (ncx < 0) { ncx += nx_; sx = -cfg_.width; }
        else if (ncx >= nx_) { ncx -= nx_; sx = cfg_.width; }
        for (std::int32_t j = head_[cell_index(ncx, ncy)]; j >= 0; j = disks_[j].next) {
          if (j <= i) continue;
          const Disk& b = disks_[j];
          const double ddx = b.x + sx - a.x, ddy = b.y + sy - a.y, s = a.r + b.r;
          if (ddx * ddx + ddy * ddy < s * s * (1.0 - tol) * (1.0 - tol))
            throw std::invalid_argument("positions: disks " + std::to_string(i) + " and " +
                                        std::to_string(j) + " overlap (distance " +
                                        fmt(std::sqrt(ddx * ddx + ddy * ddy)) + " < " + fmt(s) + ")");
        }
      }
    }
  }
  synchronize();
}

void Engine::setup_grid() {
  const double side = 2.0 * r_max_ * cfg_.cell_factor;
  nx_ = static_cast<int>(std::floor(cfg_.width / side));
  if (cfg_.geometry == Geometry::Box) {
    ny_ = static_cast<int>(std::floor(cfg_.height / side));
    if (nx_ < 3 || ny_ < 3)
      throw std::invalid_argument("phi: box too small for its disks (needs >= 3 cells of side " +
                                  fmt(side) + " per direction; use more disks or a lower area fraction)");
    hx_ = cfg_.width / nx_;
    hy_ = cfg_.height / ny_;
  } else {
    if (nx_ < 3)
      throw std::invalid_argument("width: bed narrower than 3 cells of side " + fmt(side));
    hx_ = cfg_.width / nx_;
    hy_ = side;
    // Above y1 no disk can touch the floor (bottom y - r > A >= y_w): only row 0 needs floor events.
    y1_ = cfg_.floor.A + r_max_ + 1e-9 * side;
    const double top = cfg_.lid ? cfg_.lid_height - r_max_ : cfg_.height;
    ny_ = 2 + std::max(0, static_cast<int>(std::floor((top - y1_) / hy_)));
    if (static_cast<double>(nx_) * ny_ > 4e8) throw std::invalid_argument("height: cell grid too large");
  }
  tiles_x_ = (nx_ + 3) / 4;
  head_.assign(static_cast<std::size_t>(tiles_x_) * ((ny_ + 3) / 4) * 16, -1);
}

int Engine::cell_x_of(double x) const {
  int c = static_cast<int>(std::floor(x / hx_));
  return std::min(std::max(c, 0), nx_ - 1);
}
int Engine::cell_y_of(double y) const {
  int c;
  if (cfg_.geometry == Geometry::Box) {
    c = static_cast<int>(std::floor(y / hy_));
  } else {
    if (y < y1_) return 0;
    const double k = std::floor((y - y1_) / hy_);
    c = k >= ny_ ? ny_ - 1 : 1 + static_cast<int>(k);
  }
  return std::min(std::max(c, 0), ny_ - 1);
}
double Engine::row_lo(int cy) const {
  if (cfg_.geometry == Geometry::Box) return cy * hy_;
  return cy == 0 ? -kNever : y1_ + (cy - 1) * hy_;
}
double Engine::row_hi(int cy) const {
  if (cfg_.geometry == Geometry::Box) return cy == ny_ - 1 ? cfg_.height : (cy + 1) * hy_;
  return cy == ny_ - 1 ? kNever : y1_ + cy * hy_;
}

void Engine::cell_insert(std::int32_t i, int cx, int cy) {
  const int c = cell_index(cx, cy);
  disks_[i].next = head_[c];
  head_[c] = i;
  disks_[i].cx = cx;
  disks_[i].cy = cy;
}
void Engine::cell_remove(std::int32_t i, int c) {
  std::int32_t* link = &head_[c];
  while (*link != i) link = &disks_[*link].next;
  *link = disks_[i].next;
}

void Engine::rebuild_cells() {
  std::fill(head_.begin(), head_.end(), -1);
  // Insert in reverse index order so every list reads in increasing index order.
  for (std::int32_t i = n_ - 1; i >= 0; --i) {
    Disk& d = disks_[i];
    cell_insert(i, cell_x_of(d.x), cell_y_of(d.y));
  }
}

// Cell-ordered storage: disks of one cell, and of neighbouring cells in a row, sit next to each
// other in memory, so a prediction's partners share cache lines. The order is a function of the
// positions and the original ids only (counting sort by cell, ties by id): deterministic.
void Engine::sort_by_cell() {
  const std::size_t cells = head_.size();
  std::vector<std::int32_t> start(cells + 1, 0), slot_of_id(n_);
  std::vector<std::int32_t> cell_of(n_);
  for (std::int32_t k = 0; k < n_; ++k) {
    const Disk& d = disks_[k];
    cell_of[k] = cell_index(cell_x_of(d.x), cell_y_of(d.y));
    ++start[cell_of[k] + 1];
    slot_of_id[id_[k]] = k;
  }
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  // dst[k]: new slot of the disk at slot k. Applied in place, cycle by cycle: allocating fresh
  // copies of the disk and plan arrays made the kernel zero ~130 MB of pages per sync at N = 1e6.
  // (dst reuses cell_of's storage: slot k's cell is read just before dst[k] is written.)
  std::vector<std::int32_t>& dst = cell_of;
  std::vector<double> last(n_);
  for (std::int32_t id = 0; id < n_; ++id) {
    const std::int32_t k = slot_of_id[id];
    dst[k] = start[cell_of[k]]++;
    last[dst[k]] = plans_[k].last_collision;
  }
  for (std::int32_t k = 0; k < n_; ++k) {
    // Follow the cycle through k; a visited slot is marked by dst = -1.
    if (dst[k] < 0) continue;
    Disk carry = disks_[k];
    std::int32_t carry_id = id_[k];
    std::int32_t p = dst[k];
    dst[k] = -1;
    while (p != k) {
      std::swap(carry, disks_[p]);
      std::swap(carry_id, id_[p]);
      const std::int32_t next = dst[p];
      dst[p] = -1;
      p = next;
    }
    disks_[k] = carry;
    id_[k] = carry_id;
  }
  for (std::int32_t k = 0; k < n_; ++k) {
    plans_[k] = Plan{};  // re-predicted after the sort; only the TC clock carries over
    plans_[k].last_collision = last[k];
  }
}

void Engine::synchronize() {
  for (Disk& d : disks_) {
    advance(d, now_, cfg_.g);
    // Wrap into the primary box; a disk on the far edge after round-off goes back to 0.
    if (d.x >= cfg_.width) d.x -= cfg_.width;
    if (d.x < 0.0) d.x += cfg_.width;
    if (d.x >= cfg_.width) d.x = 0.0;
    if (cfg_.geometry == Geometry::Box) {
      if (d.y >= cfg_.height) d.y -= cfg_.height;
      if (d.y < 0.0) d.y += cfg_.height;
      if (d.y >= cfg_.height) d.y = 0.0;
    }
  }
  sort_by_cell();
  rebuild_cells();
  kinetic_ = kinetic_energy();
  t_last_pair_ = now_;
  std::vector<double> times(static_cast<std::size_t>(n_));
  for (std::int32_t i = 0; i < n_; ++i) {
    predict_full(i);
    times[i] = choose_next(plans_[i]);
  }
#ifndef VIBROBED_BINARY_HEAP
  queue_.attach(&plans_[0].queue, sizeof(Plan));
#endif
  queue_.build(times.data(), n_, now_);
  guard_events_ = counters_.events;
  guard_time_ = now_;
}

// ---------------------------------------------------------------- prediction

__attribute__((always_inline)) inline void Engine::scan_cell(std::int32_t i, int ncx, int ncy, Plan& p) const {
  double sx = 0.0, sy = 0.0;
  if (ncx < 0) { ncx += nx_; sx = -cfg_.width; }
  else if (ncx >= nx_) { ncx -= nx_; sx = cfg_.width; }
  if (cfg_.geometry == Geometry::Box) {
    if (ncy < 0) { ncy += ny_; sy = -cfg_.height; }
    else if (ncy >= ny_) { ncy -= ny_; sy = cfg_.height; }
  } else if (ncy < 0 || ncy >= ny_) {
    return;
  }
  const Disk& a = disks_[i];
  const double g = cfg_.g;
  for (std::int32_t j = head_[cell_index(ncx, ncy)]; j >= 0; j = disks_[j].next) {
    if (j == i) continue;
    const Disk& b = disks_[j];
    const double dt = now_ - b.t;
    double dx, dy, dvy;
    if (g == 0.0) {
      dx = b.x + b.vx * dt + sx - a.x;
      dy = b.y + b.vy * dt + sy - a.y;
      dvy = b.vy - a.vy;
    } else {
      dx = b.x + b.vx * dt + sx - a.x;
      dy = b.y + (b.vy - 0.5 * g * dt) * dt + sy - a.y;
      dvy = b.vy - g * dt - a.vy;
    }
    const double dvx = b.vx - a.vx;
    const double bb = dx * dvx + dy * dvy;
    if (bb >= 0.0) continue;  // separating
    const double s2 = (a.r + b.r) * (a.r + b.r);
    const double c = dx * dx + dy * dy - s2;
    // The root is >= c / (-2 bb): skip the square root if that already exceeds the best.
    if (c > -2.0 * bb * (p.t_pair - now_)) continue;
    double off = 0.0;
    if (c > 0.0) {
      const double aa = dvx * dvx + dvy * dvy;
      const double disc = bb * bb - aa * c;
      if (disc < 0.0) continue;
      off = c / (-bb + std::sqrt(disc));
    }
    const double t = now_ + off;
    if (t < p.t_pair) {
      p.t_pair = t;
      p.partner = j;
      p.partner_count = b.count;
    }
  }
}

void Engine::crossing_time(std::int32_t i, Plan& p) const {
  const Disk& d = disks_[i];
  const int cx = d.cx, cy = d.cy;
  double best = kNever;
  std::uint8_t dir = 0;
  if (d.vx > 0.0) { best = linear_exit_offset(d.x, d.vx, 0.0, col_hi(cx)); dir = 0; }
  else if (d.vx < 0.0) { best = linear_exit_offset(d.x, d.vx, col_lo(cx), 0.0); dir = 1; }
  const double g = cfg_.g;
  if (g == 0.0) {  // straight line: no square roots
    const double ty = linear_exit_offset(d.y, d.vy, row_lo(cy), row_hi(cy));
    if (ty < best) { best = ty; dir = d.vy > 0.0 ? 2 : 3; }
  } else {
    // Reaching the top of the cell (before the apex) always precedes falling to its bottom.
    // Cheap lower bounds skip the square roots when the x crossing comes first anyway:
    // rising to hi takes at least (hi - y)/vy; falling c = y - lo within a time t <= best
    // needs c <= (g best/2 - vy) t.
    const double hi = row_hi(cy), lo = row_lo(cy);
    bool rises = false;
    if (d.vy > 0.0 && hi != kNever) {
      if (hi - d.y < d.vy * best) {
        const double up = parabola_up_offset(d.y, d.vy, g, hi);
        if (up != kNever) {
          rises = true;
          if (up < best) { best = up; dir = 2; }
        }
      }  // else: any up crossing comes after best; a down crossing computed below ignoring hi
         // is then later still, so testing it is harmless
    }
    if (!rises && lo != -kNever && (d.y - lo) < (0.5 * g * best - d.vy) * best) {
      const double down = parabola_down_offset(d.y, d.vy, g, lo);
      if (down < best) { best = down; dir = 3; }
    }
  }
  p.t_cross = now_ + best;
  p.cross_dir = dir;
}

void Engine::wall_time(std::int32_t i, Plan& p) const {
  p.t_wall = kNever;
  p.wall_kind = EventKind::None;
  if (cfg_.geometry != Geometry::Bed) return;
  const Disk& d = disks_[i];
  const int cy = d.cy;
  if (cy == 0) {
    // A floor contact can only happen while the disk is in row 0.
    double t = floor_contact_time(cfg_.floor, now_, d.y, d.vy, cfg_.g, d.r, p.t_cross);
    if (t != kNever) {
      if (t < now_) t = now_;
      p.t_wall = t;
      p.wall_kind = EventKind::Floor;
    }
  }
  if (cfg_.lid && cy == ny_ - 1) {
    const double off = parabola_up_offset(d.y, d.vy, cfg_.g, cfg_.lid_height - d.r);
    if (now_ + off < p.t_wall) {
      p.t_wall = now_ + off;
      p.wall_kind = EventKind::Lid;
    }
  }
}

void Engine::predict_full(std::int32_t i) {
  Plan& p = plans_[i];
  p.t_pair = kNever;
  p.partner = -1;
  const int cx = disks_[i].cx, cy = disks_[i].cy;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) scan_cell(i, cx + dx, cy + dy, p);
  crossing_time(i, p);
  wall_time(i, p);
}

void Engine::predict_after_crossing(std::int32_t i, int dir) {
  Plan& p = plans_[i];
  // The kept pair candidate is still a lower bound for all old neighbours unless its partner
  // changed trajectory; then start over.
  if (p.partner >= 0 && disks_[p.partner].count != p.partner_count) {
    predict_full(i);
    return;
  }
  const int cx = disks_[i].cx, cy = disks_[i].cy;
  switch (dir) {
    case 0: for (int d = -1; d <= 1; ++d) scan_cell(i, cx + 1, cy + d, p); break;
    case 1: for (int d = -1; d <= 1; ++d) scan_cell(i, cx - 1, cy + d, p); break;
    case 2: for (int d = -1; d <= 1; ++d) scan_cell(i, cx + d, cy + 1, p); break;
    default: for (int d = -1; d <= 1; ++d) scan_cell(i, cx + d, cy - 1, p); break;
  }
  crossing_time(i, p);
  // Wall events depend on the row: recompute them (cheap, and only in row 0 / the top row).
  wall_time(i, p);
}

double Engine::choose_next(Plan& p) {
  double t = p.t_pair;
  p.next = EventKind::Pair;
  if (p.t_cross < t) { t = p.t_cross; p.next = EventKind::Cross; }
  if (p.t_wall < t) { t = p.t_wall; p.next = p.wall_kind; }
  return t;
}

void Engine::schedule(std::int32_t i) { queue_.update(i, choose_next(plans_[i])); }

// ---------------------------------------------------------------- events

void Engine::do_pair(std::int32_t i, std::int32_t j) {
  Disk& a = disks_[i];
  Disk& b = disks_[j];
  const double g = cfg_.g;
  advance(a, now_, g);
  advance(b, now_, g);
  // Image of b nearest to a: cells are at least one diameter wide and >= 3 per periodic
  // direction, so one shift of the box length is enough.
  double dx = b.x - a.x, dy = b.y - a.y;
  const double W = cfg_.width, H = cfg_.height;
  if (dx > 0.5 * W) dx -= W; else if (dx < -0.5 * W) dx += W;
  if (cfg_.geometry == Geometry::Box) {
    if (dy > 0.5 * H) dy -= H; else if (dy < -0.5 * H) dy += H;
  }
  const double dvx = b.vx - a.vx, dvy = b.vy - a.vy;
  const double bdot = dx * dvx + dy * dvy;
  if (bdot < 0.0) {  // approaching: collide (a separating pair after round-off is left alone)
    const bool elastic = (now_ - plans_[i].last_collision < cfg_.tc) || (now_ - plans_[j].last_collision < cfg_.tc);
    const double e = elastic ? 1.0 : cfg_.e;
    const double r2 = dx * dx + dy * dy;
    // Equal masses m = 1: each disk gets (1+e)/2 of the normal relative velocity.
    const double k = 0.5 * (1.0 + e) * bdot / r2;
    a.vx += k * dx; a.vy += k * dy;
    b.vx -= k * dx; b.vy -= k * dy;
    // Virial: r_ij . dp_i with r_ij = r_i - r_j = -(dx,dy), dp_i = k (dx,dy): -k r2 > 0.
    if (g == 0.0) acc_.kinetic_integral += kinetic_ * (now_ - t_last_pair_);
    t_last_pair_ = now_;
    acc_.virial -= k * r2;
    if (!elastic && cfg_.e < 1.0) {
      const double loss = 0.25 * (1.0 - e * e) * bdot * bdot / r2;
      acc_.energy_lost_pairs += loss;
      kinetic_ -= loss;
    }
    plans_[i].last_collision = now_;
    plans_[j].last_collision = now_;
    ++a.count;
    ++b.count;
    ++counters_.pair;
  } else {
    ++counters_.check;
  }
  predict_full(i);
  schedule(i);
  predict_full(j);
  schedule(j);
}

void Engine::do_cross(std::int32_t i, int dir) {
  Disk& d = disks_[i];
  advance(d, now_, cfg_.g);
  int cx = d.cx, cy = d.cy;
  cell_remove(i, cell_index(cx, cy));
  switch (dir) {
    case 0: if (++cx == nx_) { cx = 0; d.x -= cfg_.width; } break;
    case 1: if (--cx < 0) { cx = nx_ - 1; d.x += cfg_.width; } break;
    case 2: if (++cy == ny_) { cy = 0; d.y -= cfg_.height; } break;
    default: if (--cy < 0) { cy = ny_ - 1; d.y += cfg_.height; } break;
  }
  cell_insert(i, cx, cy);
  ++counters_.cross;
  predict_after_crossing(i, dir);
  schedule(i);
}

void Engine::do_floor(std::int32_t i) {
  Disk& d = disks_[i];
  advance(d, now_, cfg_.g);
  const double vw = cfg_.floor.velocity(now_);
  const double u = d.vy - vw;  // approach speed relative to the floor (< 0: approaching)
  if (u < 0.0) {
    const double ew = (now_ - plans_[i].last_collision < cfg_.tc) ? 1.0 : cfg_.e_wall;
    const double vy_new = (1.0 + ew) * vw - ew * d.vy;
    acc_.energy_in_floor += (vy_new - d.vy) * vw;
    acc_.energy_lost_floor += 0.5 * (1.0 - ew * ew) * u * u;
    acc_.floor_impulse += vy_new - d.vy;
    d.vy = vy_new;
    // The contact lands on the floor surface: remove round-off below it.
    const double contact = cfg_.floor.height(now_) + d.r;
    if (d.y < contact) d.y = contact;
    plans_[i].last_collision = now_;
    ++d.count;
    ++counters_.floor;
  } else {
    ++counters_.check;
  }
  predict_full(i);
  schedule(i);
}

void Engine::do_lid(std::int32_t i) {
  Disk& d = disks_[i];
  advance(d, now_, cfg_.g);
  if (d.vy > 0.0) {
    d.vy = -d.vy;  // static elastic lid
    ++d.count;
    ++counters_.lid;
  } else {
    ++counters_.check;
  }
  predict_full(i);
  schedule(i);
}

void Engine::stuck(const std::string& why) const {
  std::ostringstream s;
  s.precision(10);
  s << "simulation stuck: " << why << " (time " << now_ << ", events " << counters_.events
    << ", pair " << counters_.pair << ", floor " << counters_.floor << ", crossings "
    << counters_.cross << ", checks " << counters_.check << "; next event: disk "
    << queue_.top_id() << " at t = " << queue_.top_time() << "). Likely inelastic collapse: "
    << "use a TC model time tc > 0, a larger e or e_wall.";
  throw SimulationStuck(s.str());
}

// Executes the earliest event; returns its kind (None for a stale check).
EventKind Engine::process_next() {
  const std::int32_t i = queue_.top_id();
  const double t = queue_.top_time();
  if (t > now_) now_ = t;  // an event predicted slightly in the past is executed now
  ++counters_.events;
  Plan& p = plans_[i];
  last_event_ = LastEvent{p.next, i, -1};
  switch (p.next) {
    case EventKind::Pair: {
      const std::int32_t j = p.partner;
      if (disks_[j].count == p.partner_count) {
        last_event_.j = j;
        do_pair(i, j);
      } else {  // stale: the partner changed course since the prediction
        ++counters_.check;
        last_event_.kind = EventKind::None;
        advance(disks_[i], now_, cfg_.g);
        predict_full(i);
        schedule(i);
      }
      break;
    }
    case EventKind::Cross: do_cross(i, p.cross_dir); break;
    case EventKind::Floor: do_floor(i); break;
    case EventKind::Lid: do_lid(i); break;
    default: stuck("a disk has no future event");
  }
  return last_event_.kind;
}

void Engine::guard_check() {
  const double dt = now_ - guard_time_;
  const double n_events = static_cast<double>(counters_.events - guard_events_);
  if (!(dt > 1e-12 * (1.0 + std::fabs(now_))))
    stuck("simulated time did not advance over " + std::to_string(cfg_.guard_window) + " events");
  if (n_events / (dt * n_) > cfg_.max_event_rate)
    stuck("event rate " + fmt(n_events / (dt * n_)) + " per disk per unit time exceeds max_event_rate");
  guard_events_ = counters_.events;
  guard_time_ = now_;
}

template <bool kUntilTime>
void Engine::loop(double t_stop, std::uint64_t pair_target) {
  const std::uint64_t window = cfg_.guard_window;
  for (;;) {
    if constexpr (kUntilTime) {
      if (queue_.top_time() > t_stop) break;
    } else {
      if (counters_.pair >= pair_target) break;
      if (queue_.top_time() == kNever) break;
    }
    process_next();
    // The next events' disks and plans are needed soon: start loading them now (the event
    // order is random in space, so each event otherwise starts with cache misses).
    for (std::size_t u = 0; u < 3; ++u) {
      const std::int32_t k = queue_.upcoming(u);
      if (k < 0) break;
      __builtin_prefetch(&disks_[k]);
      __builtin_prefetch(&plans_[k]);
    }
    {  // The very next event's record was prefetched one event ago: fetch its cell heads too
      // (the four corners of its 3 x 3 neighbourhood cover every 4 x 4 tile it touches).
      const Disk& d = disks_[queue_.top_id()];
      const int xl = d.cx > 0 ? d.cx - 1 : nx_ - 1, xh = d.cx + 1 < nx_ ? d.cx + 1 : 0;
      const int yl = d.cy > 0 ? d.cy - 1 : 0, yh = d.cy + 1 < ny_ ? d.cy + 1 : d.cy;
      __builtin_prefetch(&head_[cell_index(xl, yl)]);
      __builtin_prefetch(&head_[cell_index(xh, yl)]);
      __builtin_prefetch(&head_[cell_index(xl, yh)]);
      __builtin_prefetch(&head_[cell_index(xh, yh)]);
    }
    if (counters_.events - guard_events_ >= window) guard_check();
  }
}

std::tuple<int, double, std::int32_t, std::int32_t> Engine::step() {
  if (queue_.top_time() == kNever) return {static_cast<int>(EventKind::None), kNever, -1, -1};
  const EventKind k = process_next();
  const std::int32_t i = id_[last_event_.i];
  const std::int32_t j = last_event_.j >= 0 ? id_[last_event_.j] : -1;
  return {static_cast<int>(k), now_, i, j};
}

void Engine::run_until(double t, bool sync) {
  if (!(t >= now_)) throw std::invalid_argument("until: must be >= the current time " + fmt(now_));
  if (std::isinf(t)) throw std::invalid_argument("until: must be finite");
  loop<true>(t, 0);
  now_ = t;
  if (cfg_.g == 0.0) acc_.kinetic_integral += kinetic_ * (now_ - t_last_pair_);
  t_last_pair_ = now_;
  if (sync) synchronize();
}

void Engine::run_collisions(std::uint64_t n) {
  loop<false>(kNever, counters_.pair + n);
  if (cfg_.g == 0.0) acc_.kinetic_integral += kinetic_ * (now_ - t_last_pair_);
  synchronize();
}

// ---------------------------------------------------------------- state

EngineState Engine::get_state() const {
  EngineState s;
  s.time = now_;
  s.x.resize(n_); s.y.resize(n_); s.vx.resize(n_); s.vy.resize(n_); s.count.resize(n_);
  s.last_collision.resize(n_);
  for (std::int32_t k = 0; k < n_; ++k) {
    const Disk& d = disks_[k];
    if (d.t != now_) throw std::logic_error("get_state: engine not synchronised");
    const std::int32_t i = id_[k];
    s.x[i] = d.x; s.y[i] = d.y; s.vx[i] = d.vx; s.vy[i] = d.vy; s.count[i] = d.count;
    s.last_collision[i] = plans_[k].last_collision;
  }
  s.counters = counters_;
  s.acc = acc_;
  return s;
}

void Engine::set_state(const EngineState& s) {
  const auto n = static_cast<std::size_t>(n_);
  if (s.x.size() != n || s.y.size() != n || s.vx.size() != n || s.vy.size() != n ||
      s.count.size() != n || s.last_collision.size() != n)
    throw std::invalid_argument("state: arrays must have n_disks = " + std::to_string(n_) + " entries");
  if (!std::isfinite(s.time)) throw std::invalid_argument("state: time must be finite");
  std::vector<double> r(n);
  for (std::size_t k = 0; k < n; ++k) r[id_[k]] = disks_[k].r;
  const Counters c = s.counters;
  const Accumulators a = s.acc;
  // Re-validate (bounds, overlaps, floor at s.time) through the constructor path, then restore
  // clocks and counters and rebuild exactly as at the end of run_until.
  now_ = s.time;
  // A saved state may hold pairs at contact and disks on the floor up to round-off.
  validate_and_build(s.x, s.y, s.vx, s.vy, r, 1e-9);
  // validate_and_build already re-sorted the storage: map the per-disk values by id.
  for (std::size_t k = 0; k < n; ++k) {
    disks_[k].count = s.count[id_[k]];
    plans_[k].last_collision = s.last_collision[id_[k]];
  }
  counters_ = c;
  acc_ = a;
  synchronize();
}

// ---------------------------------------------------------------- observables

void Engine::positions(double* x, double* y) const {
  for (std::int32_t k = 0; k < n_; ++k) {
    Disk d = disks_[k];
    advance(d, now_, cfg_.g);
    x[id_[k]] = d.x; y[id_[k]] = d.y;
  }
}
void Engine::velocities(double* vx, double* vy) const {
  for (std::int32_t k = 0; k < n_; ++k) {
    Disk d = disks_[k];
    advance(d, now_, cfg_.g);
    vx[id_[k]] = d.vx; vy[id_[k]] = d.vy;
  }
}
void Engine::radii(double* r) const {
  for (std::int32_t k = 0; k < n_; ++k) r[id_[k]] = disks_[k].r;
}
double Engine::kinetic_energy() const {
  double k = 0.0;
  for (const Disk& d0 : disks_) {
    Disk d = d0;
    advance(d, now_, cfg_.g);
    k += 0.5 * (d.vx * d.vx + d.vy * d.vy);
  }
  return k;
}
double Engine::potential_energy() const {
  if (cfg_.g == 0.0) return 0.0;
  double u = 0.0;
  for (const Disk& d0 : disks_) {
    Disk d = d0;
    advance(d, now_, cfg_.g);
    u += cfg_.g * d.y;
  }
  return u;
}
void Engine::momentum(double* px, double* py) const {
  double a = 0.0, b = 0.0;
  for (const Disk& d0 : disks_) {
    Disk d = d0;
    advance(d, now_, cfg_.g);
    a += d.vx; b += d.vy;
  }
  *px = a; *py = b;
}
double Engine::floor_height() const {
  return cfg_.geometry == Geometry::Bed ? cfg_.floor.height(now_) : 0.0;
}
std::size_t Engine::bytes() const {
  return disks_.capacity() * sizeof(Disk) + plans_.capacity() * sizeof(Plan) +
         id_.capacity() * sizeof(std::int32_t) +
         head_.capacity() * sizeof(std::int32_t) + queue_.bytes();
}

std::vector<std::string> Engine::check_invariants(double tol) const {
  std::vector<std::string> bad;
  auto add = [&](const std::string& m) { if (bad.size() < 20) bad.push_back(m); };
  std::vector<Disk> d(disks_.begin(), disks_.end());
  for (std::int32_t i = 0; i < n_; ++i) {
    if (d[i].t > now_) add("disk " + std::to_string(id_[i]) + ": local clock ahead of now");
    advance(d[i], now_, cfg_.g);
    const int cx = d[i].cx, cy = d[i].cy;
    if (d[i].x < col_lo(cx) - tol || d[i].x > col_hi(cx) + tol ||
        (std::isfinite(row_lo(cy)) && d[i].y < row_lo(cy) - tol) ||
        (std::isfinite(row_hi(cy)) && d[i].y > row_hi(cy) + tol))
      add("disk " + std::to_string(id_[i]) + ": outside its cell");
    if (cfg_.geometry == Geometry::Bed && d[i].y - d[i].r < cfg_.floor.height(now_) - tol)
      add("disk " + std::to_string(id_[i]) + ": below the floor");
  }
  // Overlaps: exhaustive over all pairs (minimum image), independent of the cell list.
  const double W = cfg_.width, H = cfg_.height;
  if (n_ <= 20000) {
    for (std::int32_t i = 0; i < n_; ++i)
      for (std::int32_t j = i + 1; j < n_; ++j) {
        double dx = d[j].x - d[i].x, dy = d[j].y - d[i].y;
        dx -= W * std::round(dx / W);
        if (cfg_.geometry == Geometry::Box) dy -= H * std::round(dy / H);
        const double s = d[i].r + d[j].r;
        if (dx * dx + dy * dy < s * s * (1.0 - tol) * (1.0 - tol))
          add("disks " + std::to_string(id_[i]) + " and " + std::to_string(id_[j]) + " overlap: distance " +
              fmt(std::sqrt(dx * dx + dy * dy)) + " < " + fmt(s));
      }
  }
  if (!queue_.consistent()) add("event queue: heap order or index broken");
  for (std::int32_t i = 0; i < n_; ++i) {
    const Plan& p = plans_[i];
    const double t = std::min(p.t_pair, std::min(p.t_cross, p.t_wall));
    if (queue_.time_of(i) != t) add("event queue: disk " + std::to_string(id_[i]) + " time differs from its plan");
    if (t < now_) add("event queue: disk " + std::to_string(id_[i]) + " has an event in the past");
  }
  std::vector<int> seen(n_, 0);
  for (std::size_t c = 0; c < head_.size(); ++c)
    for (std::int32_t j = head_[c]; j >= 0; j = disks_[j].next) {
      ++seen[j];
      if (cell_index(disks_[j].cx, disks_[j].cy) != static_cast<int>(c)) add("cell list: disk " + std::to_string(id_[j]) + " in the wrong list");
    }
  for (std::int32_t i = 0; i < n_; ++i)
    if (seen[i] != 1) add("cell list: disk " + std::to_string(id_[i]) + " listed " + std::to_string(seen[i]) + " times");
  return bad;
}

}  // namespace vibrobed
