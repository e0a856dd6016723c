// Grad's heat-flux kernel of Enskog's collisions (theory_grad_kernel.hpp): the numpy reference's
// integrand (vibrobed.theory.enskog_anisotropic._grad_kernel_flat_numpy), one point at a time.
#include "vibrobed/theory_grad_kernel.hpp"

#include <algorithm>
#include <cmath>

namespace vibrobed::theory {

namespace {

// M_k = E[t+ t^k] for t ~ N(0, 1), k = 0..8: 2^((k+1)/2) Gamma(k/2 + 1) / (2 sqrt(pi)).
struct HalfLineMoments {
  std::array<double, 9> M;
  HalfLineMoments() {
    const double pi = std::acos(-1.0);
    for (int k = 0; k < 9; ++k) M[k] = std::pow(2.0, (k + 1) / 2.0) * std::tgamma(k / 2.0 + 1.0) / (2.0 * std::sqrt(pi));
  }
};

GaussRule3D make_rule() {
  // radii and weights: 1/r2^2 = b a root of 21 b^2 - 12 b + 1, 1/r3^2 = c = 1 - 2b, 1/r1^2 = a = (1 - b)/5
  const double b = (6.0 - std::sqrt(15.0)) / 21.0;
  const double c = 1.0 - 2.0 * b, a = (1.0 - b) / 5.0;
  GaussRule3D r{};
  int k = 0;
  r.x[k] = {0.0, 0.0, 0.0};
  r.w[k++] = 1.0 - 30.0 * a * a * a - 6.0 * b * b * b - c * c * c;
  for (double sg : {1.0, -1.0})
    for (int i = 0; i < 3; ++i) {
      r.x[k] = {0.0, 0.0, 0.0};
      r.x[k][i] = sg / std::sqrt(a);
      r.w[k++] = 5.0 * a * a * a;
    }
  const double signs2[4][2] = {{1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {-1.0, -1.0}};
  for (int i = 0; i < 3; ++i)  // the zero inserted at component i
    for (const auto& sg : signs2) {
      int j = 0;
      for (int d = 0; d < 3; ++d) r.x[k][d] = d == i ? 0.0 : sg[j++] / std::sqrt(b);
      r.w[k++] = b * b * b / 2.0;
    }
  for (double s0 : {1.0, -1.0})
    for (double s1 : {1.0, -1.0})
      for (double s2 : {1.0, -1.0}) {
        r.x[k] = {s0 / std::sqrt(c), s1 / std::sqrt(c), s2 / std::sqrt(c)};
        r.w[k++] = c * c * c / 8.0;
      }
  return r;
}

// The rule's points other than the origin come in pairs xi, -xi: one of each pair, with 2x its weight.
// (The integrand's even and odd parts in xi are formed directly: half the points, no cancellation.)
struct HalfRule {
  std::array<std::array<double, 3>, 13> x;
  std::array<double, 13> w2;
  double w0;
};

HalfRule make_half_rule() {
  const GaussRule3D& r = gauss_3d_degree7();
  HalfRule h{};
  h.w0 = r.w[0];
  int k = 0;
  for (int i = 1; i < 27; ++i) {
    const auto& x = r.x[i];
    // the representative: first non-zero component positive
    const double first = x[0] != 0.0 ? x[0] : (x[1] != 0.0 ? x[1] : x[2]);
    if (first > 0.0) {
      h.x[k] = x;
      h.w2[k++] = 2.0 * r.w[i];
    }
  }
  return h;
}

// L points at once: the hot loop's arithmetic on arrays of L values, which the compiler vectorises
// (plain element-wise loops; the same operations in the same order as for one point).
template <int L>
struct Lanes {
  double v[L];
  static Lanes all(double x) {
    Lanes r;
    for (int l = 0; l < L; ++l) r.v[l] = x;
    return r;
  }
};
template <int L>
inline Lanes<L> operator+(const Lanes<L>& a, const Lanes<L>& b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a.v[l] + b.v[l];
  return r;
}
template <int L>
inline Lanes<L> operator-(const Lanes<L>& a, const Lanes<L>& b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a.v[l] - b.v[l];
  return r;
}
template <int L>
inline Lanes<L> operator*(const Lanes<L>& a, const Lanes<L>& b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a.v[l] * b.v[l];
  return r;
}
template <int L>
inline Lanes<L> operator/(const Lanes<L>& a, const Lanes<L>& b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a.v[l] / b.v[l];
  return r;
}
template <int L>
inline Lanes<L> operator*(double a, const Lanes<L>& b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a * b.v[l];
  return r;
}
template <int L>
inline Lanes<L> operator-(const Lanes<L>& a, double b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a.v[l] - b;
  return r;
}
template <int L>
inline Lanes<L> operator+(const Lanes<L>& a, double b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a.v[l] + b;
  return r;
}
template <int L>
inline Lanes<L> operator-(double a, const Lanes<L>& b) {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = a - b.v[l];
  return r;
}

// Grad's factor minus 1 of one disk, a He3(uz) + b (ux^2 - 1) uz for ux = p t + x, uz = q t + z, as a
// cubic in t (coefficients of t^0..t^3); the parts that do not depend on (x, z) are precomputed.
template <int L>
struct GradFactor {
  Lanes<L> a, b, q, three_aq, two_p, slope2, two_bpq, f3;
  void set(int l, double p, double q_, double a_, double b_) {
    a.v[l] = a_;
    b.v[l] = b_;
    q.v[l] = q_;
    three_aq.v[l] = 3.0 * a_ * q_;
    two_p.v[l] = 2.0 * p;
    slope2.v[l] = 3.0 * a_ * q_ * q_ + b_ * p * p;
    two_bpq.v[l] = 2.0 * b_ * p * q_;
    f3.v[l] = q_ * (a_ * q_ * q_ + b_ * p * p);
  }
  void operator()(const Lanes<L>& x, const Lanes<L>& z, Lanes<L> f[4]) const {
    const Lanes<L> x2m1 = x * x - 1.0, z2 = z * z;
    f[0] = z * (a * (z2 - 3.0) + b * x2m1);
    f[1] = three_aq * (z2 - 1.0) + b * (two_p * x * z + q * x2m1);
    f[2] = slope2 * z + two_bpq * x;
    f[3] = f3;
  }
};

// One pair's input.
struct Point {
  double c, s, Tx1, Tz1, Tx2, Tz2, a1, b1, a2, b2;
};

// The kernel at L points (the numpy reference's steps, vibrobed.theory.enskog_anisotropic).
template <int L>
void kernel_block(const Point* pt, double e, bool correction_only, double* kx, double* kz) {
  static const HalfLineMoments moments;
  static const HalfRule rule = make_half_rule();
  const auto& M = moments.M;

  // In units of each component's sqrt(T) the four velocity components are a standard Gaussian in 4D;
  // G = sd t with t = nhat.u, and u = nhat t + Q xi (Q: the Householder basis normal to nhat):
  // v = nhat + sign(n0) e0, Q's columns e_j - v v_j / (1 + |n0|) (|v|^2 >= 2: no cancellation).
  double rTx[L], rTz[L], s2[L], sd[L];
  Lanes<L> n0, n1, n2, n3, v0, inv_den;
  GradFactor<L> g1, g2;
  for (int l = 0; l < L; ++l) {
    const Point& p = pt[l];
    const double rT[4] = {std::sqrt(p.Tx1), std::sqrt(p.Tz1), std::sqrt(p.Tx2), std::sqrt(p.Tz2)};
    rTx[l] = rT[0];
    rTz[l] = rT[1];
    s2[l] = std::max(p.c * p.c * (p.Tx1 + p.Tx2) + p.s * p.s * (p.Tz1 + p.Tz2), 1e-300);
    sd[l] = std::sqrt(s2[l]);
    n0.v[l] = rT[0] * p.c / sd[l];
    n1.v[l] = rT[1] * p.s / sd[l];
    n2.v[l] = rT[2] * -p.c / sd[l];
    n3.v[l] = rT[3] * -p.s / sd[l];
    v0.v[l] = n0.v[l] + (n0.v[l] >= 0.0 ? 1.0 : -1.0);
    inv_den.v[l] = 1.0 / (1.0 + std::fabs(n0.v[l]));  // (one division per point, not per xi)
    g1.set(l, n0.v[l], n1.v[l], p.a1, p.b1);
    g2.set(l, n2.v[l], n3.v[l], p.a2, p.b2);
  }
  const double one = correction_only ? 0.0 : 1.0;  // the Gaussian's part of (1 + f1)(1 + f2)

  // At one xi: E_k = E_t[t+ t^k (1 + f1)(1 + f2)] = sum_d M_(d+k) C_d, C the coefficients in t of the
  // product.  Gives the part of E_2 even in xi and the part of E_1 odd in xi (f's coefficients of
  // t^0, t^2 are odd in xi, those of t^1, t^3 even; a pair xi, -xi sums to twice these).
  auto parts = [&](const Lanes<L>& r0, const Lanes<L>& r1, const Lanes<L>& r2, const Lanes<L>& r3,
                   Lanes<L>& E2_even, Lanes<L>& E1_odd) {
    Lanes<L> f[4], h[4];
    g1(r0, r1, f);
    g2(r2, r3, h);
    const Lanes<L> P0 = f[0] * h[0];
    const Lanes<L> P1 = f[0] * h[1] + f[1] * h[0];
    const Lanes<L> P2 = f[0] * h[2] + f[1] * h[1] + f[2] * h[0];
    const Lanes<L> P3 = f[0] * h[3] + f[1] * h[2] + f[2] * h[1] + f[3] * h[0];
    const Lanes<L> P4 = f[1] * h[3] + f[2] * h[2] + f[3] * h[1];
    const Lanes<L> P5 = f[2] * h[3] + f[3] * h[2];
    const Lanes<L> P6 = f[3] * h[3];
    E2_even = M[2] * (P0 + one) + M[4] * P2 + M[6] * P4 + M[8] * P6 + M[3] * (f[1] + h[1]) + M[5] * (f[3] + h[3]);
    E1_odd = M[2] * P1 + M[4] * P3 + M[6] * P5 + M[1] * (f[0] + h[0]) + M[3] * (f[2] + h[2]);
  };

  // over xi: S2 = E[t+ t^2 phi], and E[t+ t u phi] = E[r E_1] + nhat E[t+ t^2 phi] for disk 1's components
  const Lanes<L> zero = Lanes<L>::all(0.0);
  Lanes<L> S2, E1_odd, Sx = zero, Sz = zero;
  parts(zero, zero, zero, zero, S2, E1_odd);  // the origin: the odd parts vanish there
  S2 = rule.w0 * S2;
  for (std::size_t q = 0; q < rule.x.size(); ++q) {
    const auto& xi = rule.x[q];
    const Lanes<L> proj = (xi[0] * n1 + xi[1] * n2 + xi[2] * n3) * inv_den;
    const Lanes<L> r0 = zero - v0 * proj, r1 = xi[0] - n1 * proj;
    Lanes<L> E2_even;
    parts(r0, r1, xi[1] - n2 * proj, xi[2] - n3 * proj, E2_even, E1_odd);
    const double w = rule.w2[q];
    S2 = S2 + w * E2_even;
    Sx = Sx + w * (r0 * E1_odd);
    Sz = Sz + w * (r1 * E1_odd);
  }
  const double hk = 0.5 * (1.0 + e);  // disk 1's velocity changes by -hk G k; G+ G^j = sd^(j+1) t+ t^j
  for (int l = 0; l < L; ++l) {
    const double c = pt[l].c, s = pt[l].s;
    const double sx = Sx.v[l] + n0.v[l] * S2.v[l], sz = Sz.v[l] + n1.v[l] * S2.v[l];
    kx[l] = s2[l] * (-hk * c * rTx[l] * sx + 0.5 * hk * hk * sd[l] * c * c * S2.v[l]);
    kz[l] = s2[l] * (-hk * s * rTz[l] * sz + 0.5 * hk * hk * sd[l] * s * s * S2.v[l]);
  }
}

constexpr int kLanes = 4;  // points per block of grad_kernel

}  // namespace

const GaussRule3D& gauss_3d_degree7() {
  static const GaussRule3D rule = make_rule();
  return rule;
}

std::array<double, 2> grad_kernel_point(double c, double s, double Tx1, double Tz1, double Tx2, double Tz2,
                                        double a1, double b1, double a2, double b2, double e,
                                        bool correction_only) {
  const Point p{c, s, Tx1, Tz1, Tx2, Tz2, a1, b1, a2, b2};
  std::array<double, 2> k;
  kernel_block<1>(&p, e, correction_only, &k[0], &k[1]);
  return k;
}

void grad_kernel(std::size_t n, const GradKernelInput& in, double e, bool correction_only, double* kx,
                 double* kz) {
  Point p[kLanes];
  double bx[kLanes], bz[kLanes];
  for (std::size_t i = 0; i < n; i += kLanes) {
    const std::size_t m = std::min<std::size_t>(kLanes, n - i);
    for (std::size_t l = 0; l < kLanes; ++l) {
      const std::size_t j = i + std::min(l, m - 1);  // a last, partial block repeats its last point
      p[l] = {in.c[j], in.s[j], in.Tx1[j], in.Tz1[j], in.Tx2[j], in.Tz2[j], in.a1[j], in.b1[j], in.a2[j], in.b2[j]};
    }
    kernel_block<kLanes>(p, e, correction_only, bx, bz);
    for (std::size_t l = 0; l < m; ++l) {
      kx[i + l] = bx[l];
      kz[i + l] = bz[l];
    }
  }
}

void grad_production_rows(const GradRowsInput& in, double e, bool correction_only, double* Px, double* Pz) {
  for (std::size_t j = 0; j < in.cols; ++j) Px[j] = Pz[j] = 0.0;
  Point p[kLanes];
  std::size_t col[kLanes];
  double w[kLanes], bx[kLanes], bz[kLanes];
  std::size_t m = 0;  // points in the block
  auto flush = [&]() {
    for (std::size_t l = m; l < kLanes; ++l) p[l] = p[m - 1];  // a partial block repeats its last point
    kernel_block<kLanes>(p, e, correction_only, bx, bz);
    for (std::size_t l = 0; l < m; ++l) {  // (in the points' order: each column's sum runs down the rows)
      Px[col[l]] += w[l] * bx[l];
      Pz[col[l]] += w[l] * bz[l];
    }
    m = 0;
  };
  for (std::size_t i = 0; i < in.rows; ++i)
    for (std::size_t j = 0; j < in.cols; ++j) {
      const std::size_t k = i * in.cols + j;
      if (in.w[k] == 0.0) continue;
      p[m] = {in.c[i], in.s[i], in.Tx1[j], in.Tz1[j], in.Tx2[k], in.Tz2[k], in.a1[j], in.b1[j], in.a2[k], in.b2[k]};
      col[m] = j;
      w[m++] = in.w[k];
      if (m == kLanes) flush();
    }
  if (m) flush();
}

}  // namespace vibrobed::theory
