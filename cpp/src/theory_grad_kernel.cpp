// Grad's heat-flux kernel of Enskog's collisions (theory_grad_kernel.hpp): the numpy reference's
// integrand (vibrobed.theory.enskog_anisotropic._grad_kernel_flat_numpy), point by point in blocks of lanes.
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

// Grad's factor minus 1 of one disk, a He3(uz) + b (ux^2 - 1) uz for ux = p t + x, uz = q t + z, as a
// cubic in t (coefficients of t^0..t^3); the parts that do not depend on (x, z) are precomputed, for L
// points (one per lane).
template <int L>
struct GradFactor {
  double a[L], b[L], q[L], three_aq[L], two_p[L], slope2[L], two_bpq[L], f3[L];
  void set(int l, double p, double q_, double a_, double b_) {
    a[l] = a_;
    b[l] = b_;
    q[l] = q_;
    three_aq[l] = 3.0 * a_ * q_;
    two_p[l] = 2.0 * p;
    slope2[l] = 3.0 * a_ * q_ * q_ + b_ * p * p;
    two_bpq[l] = 2.0 * b_ * p * q_;
    f3[l] = q_ * (a_ * q_ * q_ + b_ * p * p);
  }
  void operator()(int l, double x, double z, double f[4]) const {
    const double x2m1 = x * x - 1.0, z2 = z * z;
    f[0] = z * (a[l] * (z2 - 3.0) + b[l] * x2m1);
    f[1] = three_aq[l] * (z2 - 1.0) + b[l] * (two_p[l] * x * z + q[l] * x2m1);
    f[2] = slope2[l] * z + two_bpq[l] * x;
    f[3] = f3[l];
  }
};

// One pair's input.
struct Point {
  double c, s, Tx1, Tz1, Tx2, Tz2, a1, b1, a2, b2;
};

// At one xi: E_k = E_t[t+ t^k (1 + f1)(1 + f2)] = sum_d M_(d+k) C_d, C the coefficients in t of the
// product.  Gives the part of E_2 even in xi and the part of E_1 odd in xi (f's coefficients of t^0, t^2
// are odd in xi, those of t^1, t^3 even; a pair xi, -xi sums to twice these).  one: 1, or 0 for the
// correction (the Gaussian's part of the product dropped).
inline void parts(const double f[4], const double h[4], const std::array<double, 9>& M, double one,
                  double& E2_even, double& E1_odd) {
  const double P0 = f[0] * h[0];
  const double P1 = f[0] * h[1] + f[1] * h[0];
  const double P2 = f[0] * h[2] + f[1] * h[1] + f[2] * h[0];
  const double P3 = f[0] * h[3] + f[1] * h[2] + f[2] * h[1] + f[3] * h[0];
  const double P4 = f[1] * h[3] + f[2] * h[2] + f[3] * h[1];
  const double P5 = f[2] * h[3] + f[3] * h[2];
  const double P6 = f[3] * h[3];
  E2_even = M[2] * (P0 + one) + M[4] * P2 + M[6] * P4 + M[8] * P6 + M[3] * (f[1] + h[1]) + M[5] * (f[3] + h[3]);
  E1_odd = M[2] * P1 + M[4] * P3 + M[6] * P5 + M[1] * (f[0] + h[0]) + M[3] * (f[2] + h[2]);
}

// The kernel at L points (the numpy reference's steps, vibrobed.theory.enskog_anisotropic); the loops
// over the L lanes are plain scalar code, which the compiler vectorises.
template <int L>
void kernel_block(const Point* pt, double e, bool correction_only, double* kx, double* kz) {
  static const HalfLineMoments moments;
  static const HalfRule rule = make_half_rule();
  const auto& M = moments.M;
  const double one = correction_only ? 0.0 : 1.0;

  // In units of each component's sqrt(T) the four velocity components are a standard Gaussian in 4D;
  // G = sd t with t = nhat.u, and u = nhat t + Q xi (Q: the Householder basis normal to nhat):
  // v = nhat + sign(n0) e0, Q's columns e_j - v v_j / (1 + |n0|) (|v|^2 >= 2: no cancellation).
  double rTx[L], rTz[L], s2[L], sd[L], n0[L], n1[L], n2[L], n3[L], v0[L], inv_den[L];
  double S2[L], Sx[L], Sz[L];
  GradFactor<L> g1, g2;
  for (int l = 0; l < L; ++l) {
    const Point& p = pt[l];
    const double rT[4] = {std::sqrt(p.Tx1), std::sqrt(p.Tz1), std::sqrt(p.Tx2), std::sqrt(p.Tz2)};
    rTx[l] = rT[0];
    rTz[l] = rT[1];
    s2[l] = std::max(p.c * p.c * (p.Tx1 + p.Tx2) + p.s * p.s * (p.Tz1 + p.Tz2), 1e-300);
    sd[l] = std::sqrt(s2[l]);
    n0[l] = rT[0] * p.c / sd[l];
    n1[l] = rT[1] * p.s / sd[l];
    n2[l] = rT[2] * -p.c / sd[l];
    n3[l] = rT[3] * -p.s / sd[l];
    v0[l] = n0[l] + (n0[l] >= 0.0 ? 1.0 : -1.0);
    inv_den[l] = 1.0 / (1.0 + std::fabs(n0[l]));  // (one division per point, not per xi)
    g1.set(l, n0[l], n1[l], p.a1, p.b1);
    g2.set(l, n2[l], n3[l], p.a2, p.b2);
    // the origin of the rule (r = 0): the odd parts vanish there
    double f[4], h[4], E1_odd;
    g1(l, 0.0, 0.0, f);
    g2(l, 0.0, 0.0, h);
    parts(f, h, M, one, S2[l], E1_odd);
    S2[l] *= rule.w0;
    Sx[l] = Sz[l] = 0.0;
  }
  // over xi: S2 = E[t+ t^2 phi], and E[t+ t u phi] = E[r E_1] + nhat E[t+ t^2 phi] for disk 1's components
  for (std::size_t q = 0; q < rule.x.size(); ++q) {
    const double x0 = rule.x[q][0], x1 = rule.x[q][1], x2 = rule.x[q][2], w = rule.w2[q];
    for (int l = 0; l < L; ++l) {
      const double proj = (x0 * n1[l] + x1 * n2[l] + x2 * n3[l]) * inv_den[l];
      const double r0 = 0.0 - v0[l] * proj, r1 = x0 - n1[l] * proj;
      double f[4], h[4], E2_even, E1_odd;
      g1(l, r0, r1, f);
      g2(l, x1 - n2[l] * proj, x2 - n3[l] * proj, h);
      parts(f, h, M, one, E2_even, E1_odd);
      S2[l] += w * E2_even;
      Sx[l] += w * (r0 * E1_odd);
      Sz[l] += w * (r1 * E1_odd);
    }
  }
  const double hk = 0.5 * (1.0 + e);  // disk 1's velocity changes by -hk G k; G+ G^j = sd^(j+1) t+ t^j
  for (int l = 0; l < L; ++l) {
    const double c = pt[l].c, s = pt[l].s;
    const double sx = Sx[l] + n0[l] * S2[l], sz = Sz[l] + n1[l] * S2[l];
    kx[l] = s2[l] * (-hk * c * rTx[l] * sx + 0.5 * hk * hk * sd[l] * c * c * S2[l]);
    kz[l] = s2[l] * (-hk * s * rTz[l] * sz + 0.5 * hk * hk * sd[l] * s * s * S2[l]);
  }
}

constexpr int kLanes = 8;  // points per block of grad_kernel (measured: 0.16 us per point, 0.18 one at a time)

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
