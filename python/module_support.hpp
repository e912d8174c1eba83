#pragma once
// What the files of the Python module share: JSON documents as Python objects, library errors
// as ValueError named after the argument, the argument checks, the Packing the analyses take,
// and the functions each file adds its part of the module with.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/base/limits.hpp"
#include "granmod/dem/packing_file.hpp"

namespace granmod::python {

namespace py = pybind11;

// A JSON document as Python objects (dicts keep the document's key order).
inline py::object to_python(const nlohmann::ordered_json& document) {
  return py::module_::import("json").attr("loads")(document.dump());
}

// Runs `f` and re-raises granmod's InvalidArgument as ValueError("name: message").
template <class F>
auto with_name(const std::string& name, F&& f) {
  try {
    return f();
  } catch (const InvalidArgument& error) {
    throw py::value_error(name + ": " + error.what());
  }
}

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline int thread_count(int threads) {
  if (threads < 1 || threads > limits::largest_thread_count) {
    throw py::value_error("threads: must be in [1, " + std::to_string(limits::largest_thread_count) + "], got " +
                          std::to_string(threads));
  }
  return threads;
}

// For a long computation run with the GIL released: at most every 0.1 s it takes the GIL and
// raises a pending KeyboardInterrupt (Ctrl-C) as py::error_already_set, which stops the
// computation and reaches Python.
inline std::function<void()> interrupt_check() {
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return [last] {
    const auto now = std::chrono::steady_clock::now();
    if (now - *last < std::chrono::milliseconds(100)) return;
    *last = now;
    const py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  };
}

// A path argument that names nothing raises FileNotFoundError, as open() would.
inline void require_existing_path(const std::string& name, const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    PyErr_SetString(PyExc_FileNotFoundError, (name + ": no such file: " + path).c_str());
    throw py::error_already_set();
  }
}

inline double in_open_interval(const char* name, double value, double low, double high) {
  if (!(value > low && value < high)) {
    throw py::value_error(std::string(name) + ": must be in (" + format_number(low) + ", " + format_number(high) +
                          "), got " + format_number(value));
  }
  return value;
}

// A packing in memory: the scene (particles, cell, material, contact parameters and springs)
// and what made it. Python sees the particle arrays as numpy views of this storage, so edits
// in place reach the analyses and write_packing without a copy.
struct Packing {
  dem::PackingData data;
  std::string source;  // the file it was read from; empty when built from arrays
  std::string name() const { return source.empty() ? "packing" : source; }  // for messages
};

// A path argument (str or path-like) as text: os.fspath.
inline std::string path_text(const py::object& path) { return py::str(py::module_::import("os").attr("fspath")(path)); }

// A path argument (str or path-like) to write to, checked before any work (io::writable.hpp):
// ValueError naming `name` otherwise. `folder`: a folder to write files into.
std::string writable_path(const std::string& name, const py::object& path, bool folder = false);

// The packing's scene, checked (validate_scene); ValueError naming the packing's file otherwise.
dem::Scene validated_copy(const Packing& packing);

// What the analyses take: a Packing, or the path of a packing file. The scene to analyse is a
// copy, so Python may go on editing while the GIL is released.
struct SceneToAnalyse {
  dem::Scene scene;
  std::string source;  // the file; empty for a packing built in Python
  std::string name() const { return source.empty() ? "packing" : source; }
  nlohmann::ordered_json file() const {
    return source.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(source);
  }
};
SceneToAnalyse scene_to_analyse(const py::object& packing);

// Each adds its part of the module: theory_bindings.cpp, packing_bindings.cpp,
// analysis_bindings.cpp, interop_bindings.cpp, modes_bindings.cpp, relax_export_bindings.cpp.
void bind_theory_and_pack(py::module_& m);
void bind_packing(py::module_& m);
void bind_packing_files(py::module_& m);
void bind_analyses(py::module_& m);
void bind_import(py::module_& m);
void bind_modes(py::module_& m);
void bind_relax_and_export(py::module_& m);

}  // namespace granmod::python
