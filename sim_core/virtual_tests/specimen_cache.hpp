#pragma once

// The dry settled specimens, cached: the drop is the longest phase of a test and the same for
// every sweep point of a preset and seed (moisture and friction act from the compaction on).
// A cache directory holds, per specimen, specimen-<key>.ckpt (the settled dry world) and
// specimen-<key>.ckpt.phase (the drop's record: "ended start_s simulated_s").

#include <cstdint>
#include <optional>
#include <string>

#include "sim_core/virtual_tests/procedures.hpp"

namespace wetbase::sim {

// Key of the dry specimen: what it depends on, the generated particles (mixture, count,
// cylinder and seed), the container, the bodies it carries, the step, the drop's end rule, the
// damping and contact numerics, the materials and the engine version. `dry` is the world of
// the definition's dry drop (not yet stepped).
std::uint64_t specimen_key(const ProcedureDef& def, const World& dry);
// cache_dir/specimen-<key as 16 hex digits>.ckpt.
std::string specimen_cache_path(const std::string& cache_dir, std::uint64_t key);

// The drop's record beside a cached specimen (path + ".phase"); std::nullopt when unreadable.
std::optional<PhaseRecord> read_drop_record(const std::string& specimen_path);
// Written atomically (a temporary file, renamed).
void write_drop_record(const std::string& specimen_path, const PhaseRecord& drop);

}  // namespace wetbase::sim
