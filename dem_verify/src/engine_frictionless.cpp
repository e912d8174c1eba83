// The engine for frictionless Hertz contacts (SPEC 1 without tangential springs): its one instantiation.
#include "engine_impl.hpp"

namespace granmod::dem {
template class Engine<FrictionlessHertz>;
}  // namespace granmod::dem
