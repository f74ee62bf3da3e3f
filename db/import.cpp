// Importing results made elsewhere: JSON to (run, result), and Store::import_results.
#include "db/import.hpp"

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <tuple>

#include "db/internal.hpp"
#include "db/store.hpp"

namespace wetbase::db {

using detail::labelled;
using nlohmann::json;

namespace {

// The fields of a `wetbase lwd|dcp --json` object that are not inputs of the run: what it
// measured (and what follows from the specimen it built: gradation, particle count, the step
// the engine chose) and its provenance (seed, threads, hash, version, cache). The other fields
// echo the procedure's inputs (preset, mixture, moisture, friction, plate, surcharge, ...).
constexpr std::array<std::string_view, 29> kNotInputs = {
    // LWD outputs
    "deflection_um", "modulus_MPa", "peak_deflections_um", "loading_peak_deflections_um",
    "loading_deflection_um", "loading_modulus_MPa", "permanent_set_um", "converged",
    // DCP outputs
    "dpi_mm_per_blow", "penetrations_mm", "initial_penetration_mm", "boundary_affected",
    // the specimen and the run
    "solid_fraction", "fill_height_mm", "compaction_solid_fractions", "coarse_grading_number",
    "grading_number", "particles", "dt_s", "simulated_s", "wall_s", "phases", "hold",
    "preset_figures",
    // provenance
    "seed", "threads", "state_hash", "engine_version", "specimen_from_cache"};

Error bad(const std::string& origin, const std::string& detail) {
  return detail::invalid_input("import " + origin, "", detail);
}

// The inputs a result echoes: every field but kNotInputs; of "moisture", its inputs and model
// (its "derived" part is computed from them).
json result_inputs(const json& result) {
  json inputs = json::object();
  for (const auto& [key, value] : result.items()) {
    bool input = true;
    for (std::string_view k : kNotInputs)
      input = input && key != k;
    if (input)
      inputs[key] = value;
  }
  if (auto m = inputs.find("moisture"); m != inputs.end() && m->is_object())
    m->erase("derived");
  return inputs;
}

std::string checked_test(const json& doc, const std::string& origin) {
  const auto it = doc.find("test");
  if (it == doc.end() || !it->is_string() || (*it != "lwd" && *it != "dcp"))
    throw bad(origin, "\"test\" must be \"lwd\" or \"dcp\"");
  return it->get<std::string>();
}

std::int64_t checked_seed(const json& doc, const std::string& origin) {
  const auto it = doc.find("seed");
  if (it == doc.end() || !it->is_number_integer())
    throw bad(origin, "\"seed\" must be a whole number");
  return it->get<std::int64_t>();
}

int checked_threads(const json& doc, const std::string& origin) {
  const auto it = doc.find("threads");
  if (it == doc.end())
    return 1;
  if (!it->is_number_integer() || it->get<std::int64_t>() < 1 || it->get<std::int64_t>() > 4096)
    throw bad(origin, "\"threads\" must be a whole number in [1, 4096]");
  return it->get<int>();
}

void check_state_hash(const json& result, const std::string& origin) {
  const auto it = result.find("state_hash");
  const bool ok = it != result.end() && it->is_string() && it->get<std::string>().size() == 16 &&
                  it->get<std::string>().find_first_not_of("0123456789abcdef") == std::string::npos;
  if (!ok) {
    throw bad(origin,
              "\"state_hash\" must be 16 hex digits (not a wetbase lwd|dcp result without one)");
  }
}

}  // namespace

std::optional<ImportedResult> imported_result_from_json(const std::string& text,
                                                        const std::string& origin,
                                                        const std::string& file_sweep_definition) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw bad(origin, std::string("malformed JSON: ") + e.what());
  }
  if (!doc.is_object())
    throw bad(origin, "not a JSON object");
  ImportedResult out;
  out.origin = origin;
  out.sweep_definition_json = file_sweep_definition;
  if (doc.contains("run") && doc.contains("result")) {
    // An export line: the run as the database had it.
    const json& run = doc["run"];
    if (!run.is_object() || !run.contains("procedure") || !run["procedure"].is_object())
      throw bad(origin, "\"run\" must be an object with a \"procedure\" object");
    if (doc["result"].is_null())
      return std::nullopt;
    if (!doc["result"].is_object())
      throw bad(origin, "\"result\" must be an object or null");
    out.run.test = checked_test(run, origin);
    out.run.seed = checked_seed(run, origin);
    out.run.threads = checked_threads(run, origin);
    out.run.procedure_json = run["procedure"].dump();
    if (const auto dt = run.find("requested_time_step_s"); dt != run.end() && dt->is_number())
      out.run.requested_time_step_s = dt->get<double>();
    if (const auto d = run.find("sweep_definition"); d != run.end()) {
      if (!d->is_object())
        throw bad(origin, "\"run\".\"sweep_definition\" must be an object");
      out.sweep_definition_json = d->dump();
    }
    doc = doc["result"];
    check_state_hash(doc, origin);
  } else {
    check_state_hash(doc, origin);  // first: what any other JSON document lacks
    out.run.test = checked_test(doc, origin);
    out.run.seed = checked_seed(doc, origin);
    out.run.threads = checked_threads(doc, origin);
    out.run.procedure_json = json{{"result_inputs", result_inputs(doc)}}.dump();
  }
  out.result = ResultRecord::from_json(doc.dump());
  return out;
}

ImportSummary Store::import_results(const std::vector<ImportedResult>& results) {
  return labelled("import results", [&] {
    Transaction t(db_, TransactionKind::kImmediate, "import results");
    ImportSummary out;
    // The done runs' identities, read once under the write lock.
    std::set<std::tuple<std::string, std::int64_t, std::string>> known;
    Statement done(db_,
                   "SELECT test, seed, state_hash FROM runs "
                   "WHERE status = 'done' AND state_hash IS NOT NULL");
    while (done.step())
      known.emplace(done.text(0), done.int64(1), done.text(2));
    std::map<std::string, std::int64_t> sweeps;  // canonical definition -> id
    for (const ImportedResult& r : results) {
      if (!known.emplace(r.run.test, r.run.seed, r.result.state_hash.value_or("")).second) {
        ++out.duplicates;
        continue;
      }
      const std::string definition = canonical_json(r.sweep_definition_json, "sweep definition");
      auto sweep = sweeps.find(definition);
      if (sweep == sweeps.end()) {
        const SweepCreated s = find_or_insert_sweep(definition);
        sweep = sweeps.emplace(definition, s.sweep_id).first;
        out.sweep_ids.push_back(s.sweep_id);
        out.sweeps_created += s.created ? 1 : 0;
      }
      const auto [run_id, inserted] = insert_done_run(sweep->second, r.run, r.result, {});
      if (!inserted) {
        throw Error(ErrorKind::kConstraint, 0, 0, "import results", db_.path(),
                    r.origin + ": sweep " + std::to_string(sweep->second) + " has run " +
                        std::to_string(run_id) +
                        " of the same test, procedure and seed with another state hash");
      }
      ++out.imported;
    }
    for (std::int64_t id : out.sweep_ids)
      finish_sweep_if_drained(id);
    t.commit();
    return out;
  });
}

}  // namespace wetbase::db
