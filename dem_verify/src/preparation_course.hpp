#pragma once
// Where a preparation stands beside its engine: its stage, counts, the servo's memory and,
// for a checkpoint taken inside a frictionless minimisation, the minimiser's. What a
// checkpoint holds and a resume reads, in one field order (Course::serialise) used for
// writing, reading and checking.
#include <cmath>
#include <cstdint>
#include <optional>

#include "granmod/dem/enthalpy_minimiser.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/state_stream.hpp"

namespace granmod::dem {

using Stage = PreparationStage;

// What the servo learnt from its previous steps.
struct ServoMemory {
  double volumetric_slope = 0.0;  // d(p^(2/3)) / d(eps_v), from the last step
  double shear_modulus = 0.0;     // from the last deviatoric response
  // Volume strain (compression positive) since the servo began, and the largest strain at
  // which the packing was last seen unjammed: a decompression never goes more than half way
  // back to it (friction makes p path dependent, so no other bound is trusted).
  double strain = 0.0;
  double unjammed_strain = -INFINITY;
};

struct Course {
  Stage stage = Stage::compress;
  bool opened = false;      // the stage's opening relaxation is done
  int stretch = 0;          // stretches of the stress-controlled relaxation so far
  std::uint64_t steps = 0;  // at the start of the minimisation `inside`, where there is one
  int outer = 0;
  double compress_until = 0.0;  // Pa, the target of stage 1 or of the stage above p0 in progress
  ServoMemory servo;
  double seconds = 0.0;  // wall time so far
  std::optional<MinimiserMemory> inside;

  // The step the course stands at.
  std::uint64_t step() const { return steps + (inside ? inside->evaluation : 0); }

  template <class Io, class Self>
  static void serialise(Io& io, Self& course) {
    io.field(course.stage);
    io.field(course.opened);
    io.field(course.stretch);
    io.field(course.steps);
    io.memory(course.inside);
    io.field(course.outer);
    io.field(course.compress_until);
    io.field(course.servo);
    io.field(course.seconds);
  }

  void write(StateWriter& state) const;
  static Course read(StateReader& state);
};

namespace course_detail {
struct Writer {
  StateWriter& state;
  template <class T>
  void field(const T& value) {
    state.value(value);
  }
  void memory(const std::optional<MinimiserMemory>& memory) {
    state.value(memory.has_value());
    if (memory) memory->save(state);
  }
};
struct Reader {
  StateReader& state;
  template <class T>
  void field(T& value) {
    value = state.template value<T>();
  }
  void memory(std::optional<MinimiserMemory>& memory) {
    if (state.value<bool>()) memory = MinimiserMemory::read(state);
  }
};
}  // namespace course_detail

inline void Course::write(StateWriter& state) const {
  course_detail::Writer writer{state};
  serialise(writer, *this);
}

inline Course Course::read(StateReader& state) {
  course_detail::Reader reader{state};
  Course course;
  serialise(reader, course);
  return course;
}

}  // namespace granmod::dem
