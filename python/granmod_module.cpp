// granmod._core, what `import granmod` re-exports: the theory, the force fits and the packing
// analyses from Python, numpy in and out. The module binds the libraries; the documents it returns are the same JSON
// the command line prints (granmod::workflows, workflows/README.md), turned into Python objects.
#include <pybind11/pybind11.h>

#include "module_support.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "granmod: elasticity of granular sphere packings (theory, force fits, packing analyses). SI units.";
  m.attr("__version__") = GRANMOD_VERSION;
  granmod::python::bind_packing(m);  // before the functions that take or return a Packing, for their signatures
  granmod::python::bind_theory_and_pack(m);
  granmod::python::bind_packing_files(m);
  granmod::python::bind_import(m);
  granmod::python::bind_analyses(m);
  granmod::python::bind_modes(m);
  granmod::python::bind_relax_and_export(m);
}
