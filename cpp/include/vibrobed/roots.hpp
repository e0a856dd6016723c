#pragma once
// Numerically stable roots of quadratics, the building block of every event prediction.
#include <limits>

namespace vibrobed {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

// Smallest root t >= 0 of a t^2 + b t + c = 0 at which the function goes from positive to
// non-positive (an entering crossing), or kNever. Uses the 2c/(-b + sqrt(disc)) form to avoid
// cancellation. Pair collisions: a = |v|^2, b = 2 r.v, c = |r|^2 - sigma^2.
double earliest_entering_root(double a, double b, double c);

}  // namespace vibrobed
