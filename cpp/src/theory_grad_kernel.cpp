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

// Grad's factor minus 1 of one disk, a He3(uz) + b (ux^2 - 1) uz for ux = p t + x, uz = q t + z, as a
// cubic in t (coefficients of t^0..t^3); the parts that do not depend on (x, z) are precomputed.
struct GradFactor {
  double a, b, p, three_aq, two_p, slope2, two_bpq, f3;
  GradFactor(double p_, double q, double a_, double b_)
      : a(a_), b(b_), p(p_), three_aq(3.0 * a_ * q), two_p(2.0 * p_),
        slope2(3.0 * a_ * q * q + b_ * p_ * p_), two_bpq(2.0 * b_ * p_ * q),
        f3(q * (a_ * q * q + b_ * p_ * p_)), q_(q) {}
  void operator()(double x, double z, double f[4]) const {
    const double x2m1 = x * x - 1.0, z2 = z * z;
    f[0] = z * (a * (z2 - 3.0) + b * x2m1);
    f[1] = three_aq * (z2 - 1.0) + b * (two_p * x * z + q_ * x2m1);
    f[2] = slope2 * z + two_bpq * x;
    f[3] = f3;
  }

 private:
  double q_;
};

}  // namespace

const GaussRule3D& gauss_3d_degree7() {
  static const GaussRule3D rule = make_rule();
  return rule;
}

std::array<double, 2> grad_kernel_point(double c, double s, double Tx1, double Tz1, double Tx2, double Tz2,
                                        double a1, double b1, double a2, double b2, double e,
                                        bool correction_only) {
  static const HalfLineMoments moments;
  static const HalfRule rule = make_half_rule();
  const auto& M = moments.M;

  // In units of each component's sqrt(T) the four velocity components are a standard Gaussian in 4D;
  // G = sd t with t = nhat.u, and u = nhat t + Q xi (Q: the Householder basis normal to nhat).
  const double rT[4] = {std::sqrt(Tx1), std::sqrt(Tz1), std::sqrt(Tx2), std::sqrt(Tz2)};
  const double s2 = std::max(c * c * (Tx1 + Tx2) + s * s * (Tz1 + Tz2), 1e-300);
  const double sd = std::sqrt(s2);
  const double nhat[4] = {rT[0] * c / sd, rT[1] * s / sd, rT[2] * -c / sd, rT[3] * -s / sd};
  // v = nhat + sign(n0) e0; Q's columns e_j - v v_j / (1 + |n0|) (|v|^2 >= 2: no cancellation)
  const double v0 = nhat[0] + (nhat[0] >= 0.0 ? 1.0 : -1.0);
  const double den = 1.0 + std::fabs(nhat[0]);
  const GradFactor g1(nhat[0], nhat[1], a1, b1), g2(nhat[2], nhat[3], a2, b2);
  const double one = correction_only ? 0.0 : 1.0;  // the Gaussian's part of (1 + f1)(1 + f2)

  // At one xi: E_k = E_t[t+ t^k (1 + f1)(1 + f2)] = sum_d M_(d+k) C_d, C the coefficients in t of the
  // product.  Returns the part of E_2 even in xi and the part of E_1 odd in xi (f's coefficients of
  // t^0, t^2 are odd in xi, those of t^1, t^3 even; the pair's sums are twice these).
  auto parts = [&](double r0, double r1, double r2, double r3, double& E2_even, double& E1_odd) {
    double f[4], h[4];
    g1(r0, r1, f);
    g2(r2, r3, h);
    const double P0 = f[0] * h[0];
    const double P1 = f[0] * h[1] + f[1] * h[0];
    const double P2 = f[0] * h[2] + f[1] * h[1] + f[2] * h[0];
    const double P3 = f[0] * h[3] + f[1] * h[2] + f[2] * h[1] + f[3] * h[0];
    const double P4 = f[1] * h[3] + f[2] * h[2] + f[3] * h[1];
    const double P5 = f[2] * h[3] + f[3] * h[2];
    const double P6 = f[3] * h[3];
    E2_even = M[2] * (P0 + one) + M[4] * P2 + M[6] * P4 + M[8] * P6 + M[3] * (f[1] + h[1]) + M[5] * (f[3] + h[3]);
    E1_odd = M[2] * P1 + M[4] * P3 + M[6] * P5 + M[1] * (f[0] + h[0]) + M[3] * (f[2] + h[2]);
  };

  // over xi: S2 = E[t+ t^2 phi], and E[t+ t u phi] = E[r E_1] + nhat E[t+ t^2 phi] for disk 1's components
  double S2, E1_odd, Sx = 0.0, Sz = 0.0;
  parts(0.0, 0.0, 0.0, 0.0, S2, E1_odd);  // the origin: the odd parts vanish there
  S2 *= rule.w0;
  for (std::size_t q = 0; q < rule.x.size(); ++q) {
    const auto& xi = rule.x[q];
    const double proj = (nhat[1] * xi[0] + nhat[2] * xi[1] + nhat[3] * xi[2]) / den;
    const double r0 = -v0 * proj, r1 = xi[0] - nhat[1] * proj;
    double E2_even;
    parts(r0, r1, xi[1] - nhat[2] * proj, xi[2] - nhat[3] * proj, E2_even, E1_odd);
    const double w = rule.w2[q];
    S2 += w * E2_even;
    Sx += w * r0 * E1_odd;
    Sz += w * r1 * E1_odd;
  }
  Sx += nhat[0] * S2;
  Sz += nhat[1] * S2;
  const double hk = 0.5 * (1.0 + e);  // disk 1's velocity changes by -hk G k; G+ G^j = sd^(j+1) t+ t^j
  return {s2 * (-hk * c * rT[0] * Sx + 0.5 * hk * hk * sd * c * c * S2),
          s2 * (-hk * s * rT[1] * Sz + 0.5 * hk * hk * sd * s * s * S2)};
}

void grad_kernel(std::size_t n, const GradKernelInput& in, double e, bool correction_only, double* kx,
                 double* kz) {
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = grad_kernel_point(in.c[i], in.s[i], in.Tx1[i], in.Tz1[i], in.Tx2[i], in.Tz2[i], in.a1[i],
                                     in.b1[i], in.a2[i], in.b2[i], e, correction_only);
    kx[i] = k[0];
    kz[i] = k[1];
  }
}

}  // namespace vibrobed::theory
