// The engine for Hertz-Mindlin contacts with Coulomb sliding (SPEC 1): its one instantiation.
#include "engine_impl.hpp"

namespace granmod::dem {
template class Engine<HertzMindlinCoulomb>;
}  // namespace granmod::dem
