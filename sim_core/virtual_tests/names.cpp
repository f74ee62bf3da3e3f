#include "sim_core/virtual_tests/names.hpp"

#include <array>
#include <stdexcept>
#include <utility>

namespace wetbase::sim {

namespace {

constexpr std::array<std::pair<Preset, const char*>, 4> kPresets{{{Preset::kQuick, "quick"},
                                                                  {Preset::kStandard, "standard"},
                                                                  {Preset::kReport, "report"},
                                                                  {Preset::kCustom, "custom"}}};
constexpr std::array<std::pair<MoistureModel, const char*>, 6> kModels{
    {{MoistureModel::kNone, "none"},
     {MoistureModel::kExponential, "exponential"},
     {MoistureModel::kSuction, "suction"},
     {MoistureModel::kHybrid, "hybrid"},
     {MoistureModel::kComposition, "composition"},
     {MoistureModel::kLiquidBridge, "liquid-bridge"}}};
constexpr std::array<std::pair<PhaseEnd, const char*>, 4> kEnds{{{PhaseEnd::kSettled, "settled"},
                                                                 {PhaseEnd::kCap, "cap"},
                                                                 {PhaseEnd::kDuration, "duration"},
                                                                 {PhaseEnd::kInstant, "instant"}}};
constexpr std::array<std::pair<SeriesEnd, const char*>, 2> kSeriesEnds{
    {{SeriesEnd::kCompactionConverged, ", compaction converged"},
     {SeriesEnd::kDeflectionConverged, ", deflection converged"}}};
// Stages in their saved order after the drop (-1).
constexpr std::array<Stage, 6> kLwdStages{Stage::kCompaction,     Stage::kLidRemoval,
                                          Stage::kPlatePlacement, Stage::kLoadCycles,
                                          Stage::kHold,           Stage::kDone};
constexpr std::array<Stage, 5> kDcpStages{Stage::kCompaction, Stage::kConePlacement, Stage::kBlows,
                                          Stage::kHold, Stage::kDone};
// Phase names: those with a count start with the prefix and go on with a number.
constexpr std::array<std::pair<PhaseKind, const char*>, 5> kFixedPhases{
    {{PhaseKind::kDrop, "drop"},
     {PhaseKind::kLidRemoval, "settle after lid removal"},
     {PhaseKind::kPlatePlacement, "plate placement"},
     {PhaseKind::kConePlacement, "cone placement"},
     {PhaseKind::kMoistureOn, "moisture on ("}}};
constexpr std::array<std::pair<PhaseKind, const char*>, 5> kCountedPhases{
    {{PhaseKind::kCompactionImpact, "compaction impact "},
     {PhaseKind::kSeatingCycle, "seating cycle "},
     {PhaseKind::kLoadCycle, "load cycle "},
     {PhaseKind::kBlow, "blow "},
     {PhaseKind::kHold, "hold "}}};

template <typename E, std::size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& table, E value) {
  for (const auto& [e, name] : table) {
    if (e == value)
      return name;
  }
  throw std::logic_error("no name for an enum value");
}

template <typename E, std::size_t N>
std::optional<E> value_of(const std::array<std::pair<E, const char*>, N>& table,
                          std::string_view name) {
  for (const auto& [e, n] : table) {
    if (name == n)
      return e;
  }
  return std::nullopt;
}

bool all_digits(std::string_view s) {
  if (s.empty())
    return false;
  for (char c : s) {
    if (c < '0' || c > '9')
      return false;
  }
  return true;
}

}  // namespace

const char* test_name(TestKind kind) {
  return kind == TestKind::kLwd ? "lwd" : "dcp";
}

std::optional<TestKind> parse_test_kind(std::string_view name) {
  if (name == test_name(TestKind::kLwd))
    return TestKind::kLwd;
  if (name == test_name(TestKind::kDcp))
    return TestKind::kDcp;
  return std::nullopt;
}

const char* preset_name(Preset preset) {
  return name_of(kPresets, preset);
}

std::optional<Preset> parse_preset(std::string_view name) {
  const auto p = value_of(kPresets, name);
  return p == Preset::kCustom ? std::nullopt : p;
}

const char* moisture_model_name(MoistureModel model) {
  return name_of(kModels, model);
}

std::optional<MoistureModel> parse_moisture_model(std::string_view name) {
  return value_of(kModels, name);
}

int stage_number(TestKind kind, Stage stage) {
  if (stage == Stage::kDrop)
    return -1;
  const auto find = [&](const auto& stages) {
    for (std::size_t k = 0; k < stages.size(); ++k) {
      if (stages[k] == stage)
        return static_cast<int>(k);
    }
    throw std::logic_error("a stage of the other test");
  };
  return kind == TestKind::kLwd ? find(kLwdStages) : find(kDcpStages);
}

Stage stage_from_number(TestKind kind, int number) {
  if (number == -1)
    return Stage::kDrop;
  const auto at = [&](const auto& stages) {
    if (number < 0 || number >= static_cast<int>(stages.size()))
      throw std::invalid_argument("stage " + std::to_string(number) + " is no stage of the test");
    return stages[static_cast<std::size_t>(number)];
  };
  return kind == TestKind::kLwd ? at(kLwdStages) : at(kDcpStages);
}

PhaseKind phase_kind_of_name(std::string_view name) {
  for (const auto& [kind, prefix] : kCountedPhases) {
    if (name.starts_with(prefix) && all_digits(name.substr(std::string_view(prefix).size())))
      return kind;
  }
  for (const auto& [kind, fixed] : kFixedPhases) {
    if (kind == PhaseKind::kMoistureOn ? name.starts_with(fixed) && name.ends_with(")")
                                       : name == fixed)
      return kind;
  }
  throw std::invalid_argument("unknown phase '" + std::string(name) + "'");
}

const char* phase_end_name(PhaseEnd end) {
  return name_of(kEnds, end);
}

std::optional<PhaseEnd> parse_phase_end(std::string_view name) {
  return value_of(kEnds, name);
}

std::string ended_text(PhaseEnd end, SeriesEnd series) {
  std::string text = phase_end_name(end);
  if (series != SeriesEnd::kNone)
    text += name_of(kSeriesEnds, series);
  return text;
}

void parse_ended_text(std::string_view text, PhaseEnd& end, SeriesEnd& series) {
  const std::size_t comma = text.find(',');
  const auto e = parse_phase_end(text.substr(0, comma));
  const auto s = comma == std::string_view::npos ? std::optional<SeriesEnd>(SeriesEnd::kNone)
                                                 : value_of(kSeriesEnds, text.substr(comma));
  if (!e || !s)
    throw std::invalid_argument("unknown phase end '" + std::string(text) + "'");
  end = *e;
  series = *s;
}

const char* checkpoint_file_name(CheckpointSlot slot) {
  switch (slot) {
    case CheckpointSlot::kA:
      return "state-a.ckpt";
    case CheckpointSlot::kB:
      return "state-b.ckpt";
    case CheckpointSlot::kNone:
      break;
  }
  return "";
}

CheckpointSlot parse_checkpoint_file_name(std::string_view name) {
  for (CheckpointSlot s : {CheckpointSlot::kNone, CheckpointSlot::kA, CheckpointSlot::kB}) {
    if (name == checkpoint_file_name(s))
      return s;
  }
  throw std::invalid_argument("unknown checkpoint file '" + std::string(name) + "'");
}

CheckpointSlot next_checkpoint_slot(CheckpointSlot last) {
  return last == CheckpointSlot::kA ? CheckpointSlot::kB : CheckpointSlot::kA;
}

}  // namespace wetbase::sim
