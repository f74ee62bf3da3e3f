// Results made elsewhere as finished runs (db/import.hpp): reading them, duplicates, and one
// transaction per file.
#include <catch2/catch.hpp>
#include <string>

#include "db/import.hpp"
#include "tests/db/db_test_util.hpp"

using wetbase::db::Error;
using wetbase::db::ErrorKind;
using wetbase::db::imported_result_from_json;
using wetbase::db::ImportedResult;
using wetbase::db::Store;
using wetbase::db::testing::TempDir;

namespace {

constexpr const char* kFileSweep = R"({"import":{"file":"results/a.jsonl"}})";

// A result object as `wetbase lwd --json` prints it, reduced to a few fields.
std::string result_line(int seed, const std::string& state_hash, double friction = 0.3) {
  return R"({"test":"lwd","preset":"quick","friction":)" + std::to_string(friction) +
         R"(,"suction_kPa":27.5,"seed":)" + std::to_string(seed) +
         R"(,"threads":2,"deflection_um":250.5,"wall_s":12.0,"simulated_s":3.0,"dt_s":2.5e-6,)"
         R"("engine_version":"0.1.0","state_hash":")" +
         state_hash + R"("})";
}

ImportedResult imported(const std::string& line, const std::string& origin) {
  auto r = imported_result_from_json(line, origin, kFileSweep);
  REQUIRE(r);
  return *r;
}

std::string invalid_detail(const std::string& line) {
  try {
    imported_result_from_json(line, "f.jsonl:7", kFileSweep);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kInvalidInput);
    return e.detail();
  }
  FAIL("accepted: " << line);
  return "";
}

}  // namespace

TEST_CASE("A result object becomes a run of its echoed inputs", "[db][import]") {
  const ImportedResult r = imported(result_line(3, "00000000000000aa"), "a.jsonl:1");
  CHECK(r.run.test == "lwd");
  CHECK(r.run.seed == 3);
  CHECK(r.run.threads == 2);
  CHECK(r.sweep_definition_json == kFileSweep);
  // Inputs only: the outputs and the provenance are not part of the procedure.
  CHECK(r.run.procedure_json ==
        R"({"result_inputs":{"friction":0.3,"preset":"quick","suction_kPa":27.5,"test":"lwd"}})");
  CHECK(r.result.deflection_um == 250.5);
  CHECK(r.result.state_hash == "00000000000000aa");
  CHECK(r.result.time_step_s == 2.5e-6);
}

TEST_CASE("Malformed results are refused with the reason", "[db][import]") {
  CHECK(invalid_detail(R"({"test":"lwd",)").starts_with("malformed JSON"));
  CHECK(invalid_detail("[1, 2]") == "not a JSON object");
  CHECK(invalid_detail(R"({"test":"cbr","seed":1,"state_hash":"00000000000000aa"})") ==
        R"("test" must be "lwd" or "dcp")");
  CHECK(invalid_detail(R"({"test":"lwd","seed":1.5,"state_hash":"00000000000000aa"})") ==
        R"("seed" must be a whole number)");
  CHECK(invalid_detail(R"({"test":"lwd","seed":1,"state_hash":"synthetic"})")
            .starts_with(R"("state_hash" must be 16 hex digits)"));
  CHECK(invalid_detail(R"({"test":"lwd","seed":1,"threads":0,"state_hash":"00000000000000aa"})")
            .starts_with(R"("threads" must be)"));
}

TEST_CASE("An export line keeps its run's procedure and sweep, an unfinished one is skipped",
          "[db][import]") {
  const std::string run =
      R"({"test":"dcp","seed":4,"threads":1,"requested_time_step_s":1e-6,)"
      R"("procedure":{"preset":"report","blows":7},"sweep_definition":{"grid":"table5"}})";
  const ImportedResult r = imported(
      R"({"run":)" + run + R"(,"result":)" + result_line(4, "00000000000000bb") + "}", "e.jsonl:1");
  CHECK(r.run.test == "dcp");
  CHECK(r.run.procedure_json == R"({"blows":7,"preset":"report"})");
  CHECK(r.run.requested_time_step_s == 1e-6);
  CHECK(r.sweep_definition_json == R"({"grid":"table5"})");
  CHECK_FALSE(imported_result_from_json(R"({"run":)" + run + R"(,"result":null})", "e.jsonl:2",
                                        kFileSweep));
}

TEST_CASE("Importing twice stores each run once, and the same run from another file too",
          "[db][import]") {
  TempDir dir;
  Store store(dir.file("import.db"));
  const std::vector<ImportedResult> file = {imported(result_line(1, "0000000000000001"), "a:1"),
                                            imported(result_line(2, "0000000000000002"), "a:2")};
  const auto first = store.import_results(file);
  CHECK(first.imported == 2);
  CHECK(first.duplicates == 0);
  CHECK(first.sweeps_created == 1);
  REQUIRE(first.sweep_ids.size() == 1);
  const auto again = store.import_results(file);
  CHECK(again.imported == 0);
  CHECK(again.duplicates == 2);
  CHECK(again.sweep_ids.empty());
  // The same run (test, seed, state hash) in another file, with another thread count.
  auto other = imported(result_line(1, "0000000000000001"), "b:1");
  other.sweep_definition_json = R"({"import":{"file":"results/b.jsonl"}})";
  other.run.threads = 1;
  CHECK(store.import_results({other}).duplicates == 1);
  CHECK(store.sweeps().size() == 1);
  CHECK(store.runs(first.sweep_ids[0]).size() == 2);
  CHECK(store.sweep_status(first.sweep_ids[0]).done == 2);
}

TEST_CASE("A conflicting result refuses its whole file: nothing of it is stored", "[db][import]") {
  TempDir dir;
  Store store(dir.file("conflict.db"));
  REQUIRE(store.import_results({imported(result_line(1, "0000000000000001"), "a:1")}).imported ==
          1);
  // Line 1 is new; line 2 has the procedure and seed of the stored run but another state hash.
  const std::vector<ImportedResult> file = {imported(result_line(2, "0000000000000002"), "a:1"),
                                            imported(result_line(1, "00000000000000ff"), "a:2")};
  try {
    store.import_results(file);
    FAIL("a conflicting result was accepted");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kConstraint);
    INFO(e.what());
    CHECK(e.detail().starts_with("a:2: sweep 1 has run 1 of the same test, procedure and seed"));
  }
  CHECK(store.runs(1).size() == 1);  // line 1 was rolled back with the rest
  CHECK(store.integrity_check().ok);
}
