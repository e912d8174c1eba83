// The engine for Hertz-Mindlin contacts that never slide (the probes, SPEC 5): its one instantiation.
#include "engine_impl.hpp"

namespace granmod::dem {
template class Engine<HertzMindlinNoSlip>;
}  // namespace granmod::dem
