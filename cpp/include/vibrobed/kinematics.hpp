#pragma once
// Free flight under constant gravity -g y^ and the exact event-time formulas built on it.
// All formulas are written so that g = 0 reproduces straight-line motion bit for bit.
#include <cmath>

#include "vibrobed/roots.hpp"

namespace vibrobed {

// One disk's kinematic record: position and velocity refer to the disk's own clock t.
// Kept together (one cache line) because every pair prediction reads all of it for the partner.
struct Disk {
  double x, y, vx, vy;
  double t;      // local clock: the time x, y, vx, vy refer to
  double r;      // radius (polydisperse-ready)
  unsigned count;  // collisions undergone; a stored prediction is stale once its partner's changes
  int cx, cy;      // current cell, maintained by crossing events (never recomputed on the hot path)
  int next;        // next disk in the same cell's list (-1: last): in the record, so walking a
                   // cell touches only the cache lines the prediction needs anyway
};
static_assert(sizeof(Disk) == 64, "a disk record is one cache line");

inline void advance(Disk& d, double t, double g) {
  const double dt = t - d.t;
  d.x += d.vx * dt;
  d.y += (d.vy - 0.5 * g * dt) * dt;
  d.vy -= g * dt;
  d.t = t;
}

// Pair contact time after `now` from relative position (dx, dy), relative velocity (dvx, dvy),
// contact distance s. Relative motion is linear even under gravity. Returns an offset >= 0 or
// kNever. A pair at or inside contact collides now if approaching, never if separating.
inline double pair_contact_offset(double dx, double dy, double dvx, double dvy, double s) {
  const double b = dx * dvx + dy * dvy;
  if (b >= 0.0) return kNever;
  const double c = dx * dx + dy * dy - s * s;
  if (c <= 0.0) return 0.0;
  const double a = dvx * dvx + dvy * dvy;
  const double disc = b * b - a * c;
  if (disc < 0.0) return kNever;
  return c / (-b + std::sqrt(disc));  // stable form of the smaller root
}

// Time offset for a coordinate moving linearly at speed v to reach lo (v < 0) or hi (v > 0).
inline double linear_exit_offset(double x, double v, double lo, double hi) {
  if (v > 0.0) { const double t = (hi - x) / v; return t > 0.0 ? t : 0.0; }
  if (v < 0.0) { const double t = (lo - x) / v; return t > 0.0 ? t : 0.0; }
  return kNever;
}

// Earliest offset at which y(t) = y + vy t - g t^2/2 reaches the level hi from below (hi may be
// +inf). Stable root; a disk numerically past hi and still rising crosses now.
inline double parabola_up_offset(double y, double vy, double g, double hi) {
  if (!(vy > 0.0) || hi == kNever) return kNever;
  const double c = hi - y;
  if (c <= 0.0) return 0.0;
  const double disc = vy * vy - 2.0 * g * c;
  if (disc < 0.0) return kNever;
  return 2.0 * c / (vy + std::sqrt(disc));
}

// Earliest offset at which y(t) falls to the level lo (lo may be -inf). g >= 0.
inline double parabola_down_offset(double y, double vy, double g, double lo) {
  if (lo == -kNever) return kNever;
  const double c = y - lo;
  if (c <= 0.0 && vy <= 0.0) return 0.0;
  const double s = std::sqrt(std::fmax(0.0, vy * vy + 2.0 * g * c));
  if (vy > 0.0) return (vy + s) / g;  // up first, then down (kNever when g = 0)
  if (c <= 0.0) return 0.0;
  const double den = s - vy;
  return den > 0.0 ? 2.0 * c / den : kNever;
}

}  // namespace vibrobed
