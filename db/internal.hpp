#pragma once

// Shared by the store's source files; not part of db/'s interface.

#include <cstdint>
#include <string>
#include <utility>

#include "db/records.hpp"
#include "db/sqlite.hpp"

namespace wetbase::db::detail {

// Runs f; an Error from inside is re-labelled with the caller's operation ("complete job 17").
template <class F>
auto labelled(const std::string& operation, F&& f) -> decltype(f()) {
  try {
    return std::forward<F>(f)();
  } catch (const Error& e) {
    throw e.with_operation(operation);
  }
}

Error invalid_input(const std::string& operation, const std::string& path,
                    const std::string& detail);

// Column list read by read_run(), in its order.
inline constexpr const char* kRunColumns =
    "id, sweep_id, test, procedure_json, procedure_hash, seed, threads, requested_time_step_s, "
    "time_step_s, engine_version, state_hash, status, error, wall_s, simulated_s, worker, "
    "attempts, lease_expires_unix_ms, heartbeat_unix_ms, created_unix_ms, started_unix_ms, "
    "finished_unix_ms";
RunRecord read_run(const Statement& s, int first_column = 0);

// Column list of the result columns read by read_result_columns(), in its order.
inline constexpr const char* kResultColumns =
    "result_json, tau_kPa, friction, moisture_model, deflection_um, modulus_MPa, "
    "dpi_mm_per_blow, solid_fraction, fill_height_mm";
inline constexpr int kResultColumnCount = 9;
ResultRecord read_result_columns(const Statement& s, int first_column);
// A sweep that gained work (new runs, failed runs requeued) is active again; inside the
// caller's transaction.
void reopen_sweep(Database& db, std::int64_t sweep_id);

}  // namespace wetbase::db::detail
