#pragma once
// Engine<Model>'s implementation, included only by the translation units that instantiate it
// (engine_frictionless.cpp, engine_coulomb.cpp, engine_no_slip.cpp): in engine_core.hpp the
// construction, the neighbour rebuild and the force evaluation; in engine_contacts.hpp the
// contact loop and the threads' shares, in engine_steps.hpp the integration, in
// engine_measures.hpp the measures. Each part includes the core, none another part.
#include "engine_contacts.hpp"
#include "engine_core.hpp"
#include "engine_measures.hpp"
#include "engine_steps.hpp"
