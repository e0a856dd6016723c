#pragma once
// Theory, not the engine (kept out of the engine's source identity, cmake/source_identity.cmake):
// the kernel of Grad's heat-flux distribution in Enskog's collisions between heights, the C++ twin of
// vibrobed.theory.enskog_anisotropic._grad_kernel_flat_numpy (its docstrings give the derivation).
//
// For a pair with contact normal k = (c, s) from disk 1 to disk 2, each disk's velocity Gaussian with
// component temperatures (Tx, Tz) times Grad's factor 1 + a He3(uz) + b (ux^2 - 1) uz, the kernel is
// (E[G+ d(cx^2/2)], E[G+ d(cz^2/2)]) of disk 1, G the relative normal velocity, restitution e.  Exact
// to rounding: t (along the normal) by the half-line moments M_k = E[t+ t^k], the three directions
// normal to it by a 27-point Gaussian rule exact to degree 7.
#include <array>
#include <cstddef>

namespace vibrobed::theory {

// A read-only 1D array with a stride in elements (0 broadcasts one value).
struct StridedArray {
  const double* data;
  std::ptrdiff_t stride;
  double operator[](std::size_t i) const { return data[static_cast<std::ptrdiff_t>(i) * stride]; }
};

struct GradKernelInput {
  StridedArray c, s;       // the contact normal (unit)
  StridedArray Tx1, Tz1;   // disk 1's component temperatures
  StridedArray Tx2, Tz2;   // disk 2's
  StridedArray a1, b1;     // disk 1's Grad coefficients
  StridedArray a2, b2;     // disk 2's
};

// One pair: {kx, kz}.  correction_only: Grad's value minus the Gaussian one (a = b = 0), computed as
// such (no cancellation).
std::array<double, 2> grad_kernel_point(double c, double s, double Tx1, double Tz1, double Tx2, double Tz2,
                                        double a1, double b1, double a2, double b2, double e,
                                        bool correction_only);

// n pairs into kx[0..n), kz[0..n).
void grad_kernel(std::size_t n, const GradKernelInput& in, double e, bool correction_only, double* kx,
                 double* kz);

// The weighted kernel summed over a grid's rows of partners (enskog_anisotropic.grad_production):
// for each column j (disk 1 at height j) Px[j] = sum_i w[i][j] kx(i, j), Pz the same with kz, over the
// points with w != 0 (the others are skipped), in the order of the rows.  Row i has the contact normal
// (c[i], s[i]); disk 1's temperatures and coefficients (Tx1, Tz1, a1, b1) are per column, disk 2's
// (Tx2, Tz2, a2, b2) and w per point: arrays (rows, cols), C order.
struct GradRowsInput {
  std::size_t rows, cols;
  const double *c, *s;                    // (rows)
  const double *Tx1, *Tz1, *a1, *b1;      // (cols)
  const double *Tx2, *Tz2, *a2, *b2, *w;  // (rows, cols)
};
void grad_production_rows(const GradRowsInput& in, double e, bool correction_only, double* Px, double* Pz);

// The 27-point rule for the standard Gaussian in 3D (exact to degree 7), in the numpy reference's
// order: the origin, the 6 axis points, the 12 edge points, the 8 corners.
struct GaussRule3D {
  std::array<std::array<double, 3>, 27> x;
  std::array<double, 27> w;
};
const GaussRule3D& gauss_3d_degree7();

}  // namespace vibrobed::theory
