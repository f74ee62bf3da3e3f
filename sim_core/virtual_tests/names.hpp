#pragma once

// The virtual tests' typed choices, and their names. Names are parsed into these at the
// boundary (JSON, command line, saved progress) and printed from them; the code decides on the
// enums only. The names are part of the result and progress formats: never change one.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace wetbase::sim {

enum class TestKind { kLwd, kDcp };
// "lwd" / "dcp".
const char* test_name(TestKind kind);
// "lwd" or "dcp"; nullopt for any other name.
std::optional<TestKind> parse_test_kind(std::string_view name);

// The procedure presets (presets.hpp); kCustom for a definition built otherwise.
enum class Preset { kQuick, kStandard, kReport, kCustom };
// "quick", "standard", "report", "custom".
const char* preset_name(Preset preset);
// quick, standard and report; std::nullopt for any other name ("custom" included).
std::optional<Preset> parse_preset(std::string_view name);

// The moisture models of docs/moisture.md (the scene format's moisture.law).
enum class MoistureModel { kNone, kExponential, kSuction, kHybrid, kComposition, kLiquidBridge };
// "none", "exponential", "suction", "hybrid", "composition", "liquid-bridge".
const char* moisture_model_name(MoistureModel model);
std::optional<MoistureModel> parse_moisture_model(std::string_view name);

// Material indices of a procedure's scene (ProcedureDef::laws.materials): the particles and the
// DCP surcharge (granite), the container, lid, plate and cone (steel).
inline constexpr std::uint32_t kGraniteMaterial = 0;
inline constexpr std::uint32_t kSteelMaterial = 1;

// Where a run stands (ProcedureProgress::stage), in order. LWD: drop, compaction, lid removal,
// plate placement, load cycles, hold, done. DCP: drop, compaction, cone placement, blows, hold,
// done. Saved as the numbers of stage_number: -1 for the drop, then 0, 1, ... per test, so a
// finished run saved before the hold existed ("done" then = the hold's number now) resumes into
// the hold when given one.
enum class Stage {
  kDrop,
  kCompaction,
  kLidRemoval,
  kPlatePlacement,
  kLoadCycles,
  kConePlacement,
  kBlows,
  kHold,
  kDone
};
int stage_number(TestKind kind, Stage stage);
// Throws std::invalid_argument for a number that is no stage of that test.
Stage stage_from_number(TestKind kind, int number);

// What a phase is (PhaseRecord::kind); its name adds the count ("load cycle 2").
enum class PhaseKind {
  kDrop,
  kMoistureOn,
  kCompactionImpact,
  kLidRemoval,
  kPlatePlacement,
  kSeatingCycle,
  kLoadCycle,
  kConePlacement,
  kBlow,
  kHold
};
// The kind of a phase name as the procedures write them ("hold 3" -> kHold); throws
// std::invalid_argument for a name no procedure writes.
PhaseKind phase_kind_of_name(std::string_view name);

// How a phase ended: at rest (SettleMonitor), at its cap, after its fixed length, or at once.
enum class PhaseEnd { kSettled, kCap, kDuration, kInstant };
// "settled", "cap", "duration", "instant".
const char* phase_end_name(PhaseEnd end);
std::optional<PhaseEnd> parse_phase_end(std::string_view name);
// The phase that ends a series says so: the compaction's solid fraction or the LWD's peak
// deflection changed by less than its tolerance.
enum class SeriesEnd { kNone, kCompactionConverged, kDeflectionConverged };
// The record's "ended" text: "settled", "cap, compaction converged", ...
std::string ended_text(PhaseEnd end, SeriesEnd series);
// Parses ended_text's form; throws std::invalid_argument otherwise.
void parse_ended_text(std::string_view text, PhaseEnd& end, SeriesEnd& series);

// A run directory's two checkpoint files, written alternately (run_directory.hpp).
enum class CheckpointSlot { kNone, kA, kB };
// "state-a.ckpt", "state-b.ckpt"; "" for kNone.
const char* checkpoint_file_name(CheckpointSlot slot);
// Throws std::invalid_argument for other names ("" is kNone).
CheckpointSlot parse_checkpoint_file_name(std::string_view name);
// The slot the next checkpoint goes to: the other one.
CheckpointSlot next_checkpoint_slot(CheckpointSlot last);

}  // namespace wetbase::sim
