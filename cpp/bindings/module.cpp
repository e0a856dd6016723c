// nanobind module vibrobed._engine: thin layer; each export_*.cpp registers one concept.
#include <nanobind/nanobind.h>

#include "vibrobed/version.hpp"

namespace nb = nanobind;

void export_prediction(nb::module_& m);
void export_floor(nb::module_& m);
void export_engine(nb::module_& m);
void export_theory(nb::module_& m);  // the theory's kernels (not the engine)

NB_MODULE(_engine, m) {
  m.doc() = "vibrobed C++ event-driven engine";
  m.def("version", &vibrobed::engine_version, "Version of the C++ engine.");
  m.def("source_identity", &vibrobed::source_identity,
        "16 hex digits of the SHA-256 of the engine's source files, made at build time.");
  export_prediction(m);
  export_floor(m);
  export_engine(m);
  export_theory(m);
}
