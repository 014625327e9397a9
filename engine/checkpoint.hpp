#pragma once
// Whole-state snapshots: particles, contacts with their spring history, cell, controller,
// counters, energy ledger and random state. Restoring one and stepping continues bit-identically
// (Box2D's snapshot test idea). The engine makes bytes; writing them to a file is the caller's.
#include "engine/scene.hpp"

#include <string>

namespace vsl {

std::string save_checkpoint(const Scene& s);
/// Throws std::runtime_error if the bytes are not a checkpoint of this version.
Scene load_checkpoint(const std::string& bytes);

/// FNV-1a hash of the dynamic state (positions, velocities, spins, history, cell, time):
/// a cheap way to compare two runs bit for bit.
std::uint64_t state_hash(const Scene& s);

} // namespace vsl
