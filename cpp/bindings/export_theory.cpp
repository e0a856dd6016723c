// nanobind layer for the theory's C++ kernels (theory_grad_kernel.hpp): 1D float64 arrays in (any
// stride, 0 to broadcast; no copies), new arrays out.  Theory, not the engine: kept out of the
// engine's source identity (cmake/source_identity.cmake).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>

#include <cstddef>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include "vibrobed/theory_grad_kernel.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using InArray = nb::ndarray<const double, nb::ndim<1>, nb::device::cpu>;
using OutArray = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

OutArray new_array(std::size_t n, double** data) {
  double* p = new double[n > 0 ? n : 1];
  nb::capsule owner(p, [](void* q) noexcept { delete[] static_cast<double*>(q); });
  *data = p;
  const std::size_t shape[1] = {n};
  return OutArray(p, 1, shape, owner);
}

vibrobed::theory::StridedArray strided(const InArray& a, std::size_t n, const char* name) {
  if (a.shape(0) != n)
    throw std::invalid_argument(std::string("grad_kernel: ") + name + " has " + std::to_string(a.shape(0)) +
                                " values, c has " + std::to_string(n));
  return {a.data(), static_cast<std::ptrdiff_t>(a.stride(0))};
}

std::pair<OutArray, OutArray> grad_kernel(const InArray& c, const InArray& s, const InArray& Tx1,
                                          const InArray& Tz1, const InArray& Tx2, const InArray& Tz2,
                                          const InArray& a1, const InArray& b1, const InArray& a2,
                                          const InArray& b2, double e, bool correction_only) {
  const std::size_t n = c.shape(0);
  const vibrobed::theory::GradKernelInput in{
      strided(c, n, "c"),     strided(s, n, "s"),     strided(Tx1, n, "Tx1"), strided(Tz1, n, "Tz1"),
      strided(Tx2, n, "Tx2"), strided(Tz2, n, "Tz2"), strided(a1, n, "a1"),   strided(b1, n, "b1"),
      strided(a2, n, "a2"),   strided(b2, n, "b2")};
  double *kx, *kz;
  OutArray out_x = new_array(n, &kx), out_z = new_array(n, &kz);
  {
    nb::gil_scoped_release release;
    vibrobed::theory::grad_kernel(n, in, e, correction_only, kx, kz);
  }
  return {std::move(out_x), std::move(out_z)};
}

using InGrid = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using InRow = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

std::pair<OutArray, OutArray> grad_production_rows(const InRow& c, const InRow& s, const InRow& Tx1,
                                                   const InRow& Tz1, const InRow& a1, const InRow& b1,
                                                   const InGrid& Tx2, const InGrid& Tz2, const InGrid& a2,
                                                   const InGrid& b2, const InGrid& w, double e,
                                                   bool correction_only) {
  const std::size_t rows = w.shape(0), cols = w.shape(1);
  auto need = [](std::size_t got, std::size_t want, const char* name, const char* of) {
    if (got != want)
      throw std::invalid_argument(std::string("grad_production_rows: ") + name + " has " + std::to_string(got) +
                                  " values, w has " + std::to_string(want) + " " + of);
  };
  need(c.shape(0), rows, "c", "rows");
  need(s.shape(0), rows, "s", "rows");
  for (const auto* a : {&Tx1, &Tz1, &a1, &b1}) need(a->shape(0), cols, "a disk-1 array", "columns");
  for (const auto* a : {&Tx2, &Tz2, &a2, &b2}) {
    need(a->shape(0), rows, "a disk-2 array", "rows");
    need(a->shape(1), cols, "a disk-2 array", "columns");
  }
  const vibrobed::theory::GradRowsInput in{rows,      cols,      c.data(),   s.data(),   Tx1.data(), Tz1.data(),
                                           a1.data(), b1.data(), Tx2.data(), Tz2.data(), a2.data(),  b2.data(),
                                           w.data()};
  double *Px, *Pz;
  OutArray out_x = new_array(cols, &Px), out_z = new_array(cols, &Pz);
  {
    nb::gil_scoped_release release;
    vibrobed::theory::grad_production_rows(in, e, correction_only, Px, Pz);
  }
  return {std::move(out_x), std::move(out_z)};
}

}  // namespace

void export_theory(nb::module_& m) {
  m.def("grad_kernel", &grad_kernel, "c"_a, "s"_a, "Tx1"_a, "Tz1"_a, "Tx2"_a, "Tz2"_a, "a1"_a, "b1"_a, "a2"_a,
        "b2"_a, "e"_a, "correction_only"_a,
        "Grad's heat-flux kernel of Enskog's collisions, (kx, kz) per pair (1D float64 arrays of one length;"
        " vibrobed.theory.enskog_anisotropic.grad_kernel is the documented entry point).");
  m.def("grad_production_rows", &grad_production_rows, "c"_a, "s"_a, "Tx1"_a, "Tz1"_a, "a1"_a, "b1"_a, "Tx2"_a,
        "Tz2"_a, "a2"_a, "b2"_a, "w"_a, "e"_a, "correction_only"_a,
        "Per column j, sum over rows i of w[i, j] times Grad's kernel of row i's normal (c[i], s[i]), disk 1"
        " at column j, disk 2 at (i, j); points with w = 0 skipped (enskog_anisotropic.grad_production).");
}
