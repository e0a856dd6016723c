// theory_grad_kernel.hpp under ASan/UBSan: the 27-point rule's exactness, the Gaussian kernel's closed
// form, energy conservation of elastic collisions for Grad velocities, and the blocked array kernel
// (strides, broadcast, a partial last block) against the one-point kernel.
#include <vector>

#include "check.hpp"
#include "vibrobed/theory_grad_kernel.hpp"

using namespace vibrobed::theory;

// E[x^k] for x ~ N(0, 1)
static double gauss_moment(int k) {
  if (k % 2) return 0.0;
  double m = 1.0;
  for (int j = k - 1; j > 0; j -= 2) m *= j;
  return m;
}

static void test_rule_is_exact_to_degree_7() {
  const GaussRule3D& r = gauss_3d_degree7();
  for (double w : r.w) CHECK(w > 0.0);
  for (int p = 0; p <= 7; ++p)
    for (int q = 0; p + q <= 7; ++q)
      for (int s = 0; p + q + s <= 7; ++s) {
        double sum = 0.0;
        for (std::size_t i = 0; i < r.w.size(); ++i)
          sum += r.w[i] * std::pow(r.x[i][0], p) * std::pow(r.x[i][1], q) * std::pow(r.x[i][2], s);
        CHECK_NEAR(sum, gauss_moment(p) * gauss_moment(q) * gauss_moment(s), 1e-13);
      }
}

// Gaussian velocities (a = b = 0): E[G+ (-h G c v1x + h^2 G^2 c^2 / 2)] with E[v1x | G] = c Tx1 G / s^2 and
// E[G+ G^2] = sqrt(2/pi) s^3: h c^2 sqrt(2/pi) s (h s^2/2 - Tx1), h = (1 + e)/2.
static void test_gaussian_closed_form() {
  const double e = 0.8, h = 0.5 * (1.0 + e);
  const double angles[] = {0.3, 1.2, -2.5, 0.0, 0.5 * vbtest::kPi};
  for (double th : angles) {
    const double c = std::cos(th), s = std::sin(th);
    const double Tx1 = 0.7, Tz1 = 2.3, Tx2 = 1.9, Tz2 = 0.4;
    const double s2 = c * c * (Tx1 + Tx2) + s * s * (Tz1 + Tz2), sd = std::sqrt(s2);
    const double k = std::sqrt(2.0 / vbtest::kPi) * sd;
    const auto got = grad_kernel_point(c, s, Tx1, Tz1, Tx2, Tz2, 0.0, 0.0, 0.0, 0.0, e, false);
    CHECK_NEAR(got[0], h * c * c * k * (h * s2 / 2.0 - Tx1), 1e-14);
    CHECK_NEAR(got[1], h * s * s * k * (h * s2 / 2.0 - Tz1), 1e-14);
    const auto corr = grad_kernel_point(c, s, Tx1, Tz1, Tx2, Tz2, 0.0, 0.0, 0.0, 0.0, e, true);
    CHECK(corr[0] == 0.0 && corr[1] == 0.0);  // nothing to correct
  }
}

// Elastic pairs keep their energy whatever the velocity distributions: disk 1's gain and disk 2's
// (seen from disk 2, the normal reversed) cancel, Grad factors and all.
static void test_elastic_collisions_conserve_energy() {
  const double th = 0.9, c = std::cos(th), s = std::sin(th);
  const double T1[2] = {0.6, 1.7}, T2[2] = {1.3, 0.5}, g1[2] = {0.4, -0.7}, g2[2] = {-0.3, 0.9};
  const auto one = grad_kernel_point(c, s, T1[0], T1[1], T2[0], T2[1], g1[0], g1[1], g2[0], g2[1], 1.0, false);
  const auto two = grad_kernel_point(-c, -s, T2[0], T2[1], T1[0], T1[1], g2[0], g2[1], g1[0], g1[1], 1.0, false);
  const double scale = std::fabs(one[0]) + std::fabs(one[1]) + std::fabs(two[0]) + std::fabs(two[1]);
  CHECK(scale > 0.1);
  CHECK_NEAR(one[0] + one[1] + two[0] + two[1], 0.0, 1e-14 * scale);
  CHECK(std::fabs(one[0] + one[1]) > 1e-3 * scale);  // (a real exchange, not a trivial zero)
}

static void test_array_kernel_is_the_point_kernel() {
  const std::size_t n = 11;  // one full block of eight and a partial one
  std::vector<double> c(n), s(n), T(4 * n), g(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double th = -2.0 + 0.6 * i;
    c[i] = std::cos(th);
    s[i] = std::sin(th);
    for (int k = 0; k < 4; ++k) {
      T[4 * i + k] = std::exp(0.5 * std::sin(1.0 + i + 2.0 * k));
      g[4 * i + k] = 0.8 * std::cos(3.0 * i + k);
    }
  }
  const double e = 0.9;
  // temperatures and coefficients interleaved (stride 4); disk 2's a broadcast (stride 0)
  const GradKernelInput in{{c.data(), 1}, {s.data(), 1}, {&T[0], 4}, {&T[1], 4}, {&T[2], 4}, {&T[3], 4},
                           {&g[0], 4},    {&g[1], 4},    {&g[2], 0}, {&g[3], 4}};
  std::vector<double> kx(n), kz(n);
  for (bool corr : {false, true}) {
    grad_kernel(n, in, e, corr, kx.data(), kz.data());
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = grad_kernel_point(c[i], s[i], T[4 * i], T[4 * i + 1], T[4 * i + 2], T[4 * i + 3], g[4 * i],
                                       g[4 * i + 1], g[2], g[4 * i + 3], e, corr);
      CHECK_NEAR(kx[i], k[0], 1e-15 * (1.0 + std::fabs(k[0])));
      CHECK_NEAR(kz[i], k[1], 1e-15 * (1.0 + std::fabs(k[1])));
    }
  }
  grad_kernel(0, in, e, false, nullptr, nullptr);  // nothing to do
}

int main() {
  test_rule_is_exact_to_degree_7();
  test_gaussian_closed_form();
  test_elastic_collisions_conserve_energy();
  test_array_kernel_is_the_point_kernel();
  return vbtest::finish("test_grad_kernel");
}
