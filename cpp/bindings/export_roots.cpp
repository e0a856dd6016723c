#include <nanobind/nanobind.h>

#include "vibrobed/roots.hpp"

namespace nb = nanobind;

void export_roots(nb::module_& m) {
  m.def("earliest_entering_root", &vibrobed::earliest_entering_root, nb::arg("a"), nb::arg("b"),
        nb::arg("c"),
        "Smallest t >= 0 with a t^2 + b t + c crossing to <= 0 (inf if none); stable form.");
}
