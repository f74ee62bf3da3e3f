#include "sim_core/virtual_tests/run_directory.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace wetbase::sim {

namespace {

using nlohmann::json;

json number_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json numbers_or_null(const std::vector<double>& v) {
  json out = json::array();
  for (double x : v)
    out.push_back(number_or_null(x));
  return out;
}

double num(const json& v) {
  return v.is_null() ? NAN : v.get<double>();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

json phases_json(const std::vector<PhaseRecord>& phases) {
  json out = json::array();
  for (const PhaseRecord& p : phases) {
    out.push_back({{"name", p.name},
                   {"ended", ended_text(p.ended, p.series)},
                   {"start_s", p.start_s},
                   {"simulated_s", p.simulated_s},
                   {"wall_s", p.wall_s}});
  }
  return out;
}

json monitor_json(const SettleMonitor::Memory& m) {
  return {{"settled", m.settled},
          {"started", m.started},
          {"has_previous", m.has_previous},
          {"window_start", m.window_start},
          {"next_subsample", m.next_subsample},
          {"count", m.count},
          {"sums", {m.sum_height, m.sum_speed, m.sum_body_z}},
          {"previous", {m.previous_height, m.previous_speed, m.previous_body_z}},
          {"rates", {m.height_rate, m.speed_rate, m.body_rate}},
          {"mean_speed", m.mean_speed}};
}

json phase_progress_json(const PhaseProgress& p) {
  return {{"active", p.active},
          {"name", p.name},
          {"start_s", p.start_s},
          {"wall_s", p.wall_s},
          {"reference_z_m", p.reference_z_m},
          {"lowest_z_m", p.lowest_z_m},
          {"lowest_in_loading_z_m", number_or_null(p.lowest_in_loading_z_m)},
          {"monitor", monitor_json(p.monitor)}};
}

json history_json(const std::vector<HistoryRow>& history) {
  json rows = json::array();
  for (const HistoryRow& h : history) {
    rows.push_back({h.time_s, h.mean_height_m, h.mean_speed_m_per_s,
                    number_or_null(h.solid_fraction), number_or_null(h.compactor_z_m),
                    h.compactor_velocity_m_per_s, number_or_null(h.instrument_z_m),
                    h.instrument_velocity_m_per_s, h.load_N, h.phase,
                    number_or_null(h.kinetic_energy_J)});
  }
  return rows;
}

json bridges_json(const BridgeDistribution& b) {
  return {{"water_volume_m3", b.water_volume_m3},
          {"bridge_volume_m3", b.bridge_volume_m3},
          {"critical_half_separation_m", b.critical_half_separation_m},
          {"bridges", b.bridges},
          {"iterations", b.iterations}};
}

SettleMonitor::Memory monitor_from_json(const json& m) {
  SettleMonitor::Memory mm;
  mm.settled = m.at("settled").get<bool>();
  mm.started = m.at("started").get<bool>();
  mm.has_previous = m.at("has_previous").get<bool>();
  mm.window_start = m.at("window_start").get<double>();
  mm.next_subsample = m.at("next_subsample").get<double>();
  mm.count = m.at("count").get<int>();
  mm.sum_height = m.at("sums").at(0).get<double>();
  mm.sum_speed = m.at("sums").at(1).get<double>();
  mm.sum_body_z = m.at("sums").at(2).get<double>();
  mm.previous_height = m.at("previous").at(0).get<double>();
  mm.previous_speed = m.at("previous").at(1).get<double>();
  mm.previous_body_z = m.at("previous").at(2).get<double>();
  mm.height_rate = m.at("rates").at(0).get<double>();
  mm.speed_rate = m.at("rates").at(1).get<double>();
  mm.body_rate = m.at("rates").at(2).get<double>();
  mm.mean_speed = m.at("mean_speed").get<double>();
  return mm;
}

PhaseProgress phase_progress_from_json(const json& ph) {
  PhaseProgress p;
  p.active = ph.at("active").get<bool>();
  p.name = ph.at("name").get<std::string>();
  p.start_s = ph.at("start_s").get<double>();
  p.wall_s = ph.at("wall_s").get<double>();
  p.reference_z_m = ph.at("reference_z_m").get<double>();
  p.lowest_z_m = ph.at("lowest_z_m").get<double>();
  // Runs saved before the loading window existed: NaN, so their cycle reads as not measured.
  // NaN (saved as null) when the phase was itself resumed from such a run.
  p.lowest_in_loading_z_m =
      ph.contains("lowest_in_loading_z_m") ? num(ph.at("lowest_in_loading_z_m")) : NAN;
  p.monitor = monitor_from_json(ph.at("monitor"));
  return p;
}

PhaseRecord phase_record_from_json(const json& r) {
  PhaseRecord p;
  p.name = r.at("name").get<std::string>();
  p.kind = phase_kind_of_name(p.name);
  parse_ended_text(r.at("ended").get<std::string>(), p.ended, p.series);
  p.start_s = r.at("start_s").get<double>();
  p.simulated_s = r.at("simulated_s").get<double>();
  p.wall_s = r.at("wall_s").get<double>();
  return p;
}

HistoryRow history_row_from_json(const json& r) {
  HistoryRow h{r.at(0).get<double>(), r.at(1).get<double>(),
               r.at(2).get<double>(), num(r.at(3)),
               num(r.at(4)),          r.at(5).get<double>(),
               num(r.at(6)),          r.at(7).get<double>(),
               r.at(8).get<double>(), r.at(9).get<std::string>()};
  h.phase_kind = phase_kind_of_name(h.phase);
  h.kinetic_energy_J = r.size() > 10 ? num(r.at(10)) : NAN;  // older runs: no energy
  return h;
}

BridgeDistribution bridges_from_json(const json& b) {
  BridgeDistribution d;
  d.water_volume_m3 = b.at("water_volume_m3").get<double>();
  d.bridge_volume_m3 = b.at("bridge_volume_m3").get<double>();
  d.critical_half_separation_m = b.at("critical_half_separation_m").get<double>();
  d.bridges = b.at("bridges").get<std::size_t>();
  d.iterations = b.at("iterations").get<int>();
  return d;
}

// The measurements so far (compaction, LWD cycles, DCP blows).
void read_measurements(const json& j, ProcedureProgress& p) {
  p.compaction_solid_fractions = j.at("compaction_solid_fractions").get<std::vector<double>>();
  p.compacted_fill_height_m = j.at("compacted_fill_height_m").get<double>();
  p.compacted_solid_fraction = j.at("compacted_solid_fraction").get<double>();
  p.peak_deflections_m = j.at("peak_deflections_m").get<std::vector<double>>();
  p.permanent_sets_m = j.at("permanent_sets_m").get<std::vector<double>>();
  if (j.contains("loading_peak_deflections_m")) {
    for (const json& d : j.at("loading_peak_deflections_m"))
      p.loading_peak_deflections_m.push_back(num(d));
  }
  p.loading_peak_deflections_m.resize(p.peak_deflections_m.size(), NAN);  // older runs
  p.initial_penetration_m = j.at("initial_penetration_m").get<double>();
  p.penetrations_m = j.at("penetrations_m").get<std::vector<double>>();
  p.lowest_tip_above_floor_m = j.at("lowest_tip_above_floor_m").get<double>();
}

}  // namespace

json progress_json(const ProcedureProgress& p, TestKind kind) {
  json frames = json::array();
  for (const VtkFrame& f : p.vtk_frames)
    frames.push_back({f.time_s, f.file});
  return {{"format", 1},
          {"stage", stage_number(kind, p.stage)},
          {"counter", p.counter},
          {"phase", phase_progress_json(p.phase)},
          {"phases", phases_json(p.phases)},
          {"compaction_solid_fractions", p.compaction_solid_fractions},
          {"compacted_fill_height_m", p.compacted_fill_height_m},
          {"compacted_solid_fraction", p.compacted_solid_fraction},
          {"peak_deflections_m", p.peak_deflections_m},
          {"loading_peak_deflections_m", numbers_or_null(p.loading_peak_deflections_m)},
          {"permanent_sets_m", p.permanent_sets_m},
          {"initial_penetration_m", p.initial_penetration_m},
          {"penetrations_m", p.penetrations_m},
          {"lowest_tip_above_floor_m", p.lowest_tip_above_floor_m},
          {"history", history_json(p.history)},
          {"vtk_frames", frames},
          {"specimen_from_cache", p.specimen_from_cache},
          {"bridges", bridges_json(p.bridges)},
          {"specimen_checkpoint", p.specimen_checkpoint},
          {"checkpoint_file", checkpoint_file_name(p.checkpoint)},
          {"wall_s", p.wall_s}};
}

ProcedureProgress progress_from_json(const json& j, TestKind kind) {
  if (j.value("format", 0) != 1)
    throw std::runtime_error("progress.json: unknown format");
  ProcedureProgress p;
  try {
    p.stage = stage_from_number(kind, j.at("stage").get<int>());
    p.checkpoint = parse_checkpoint_file_name(j.at("checkpoint_file").get<std::string>());
    for (const json& r : j.at("phases"))
      p.phases.push_back(phase_record_from_json(r));
    for (const json& r : j.at("history"))
      p.history.push_back(history_row_from_json(r));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("progress.json: ") + e.what());
  }
  p.counter = j.at("counter").get<int>();
  p.phase = phase_progress_from_json(j.at("phase"));
  read_measurements(j, p);
  if (j.contains("bridges"))
    p.bridges = bridges_from_json(j.at("bridges"));
  for (const json& f : j.at("vtk_frames"))
    p.vtk_frames.push_back({f.at(0).get<double>(), f.at(1).get<std::string>()});
  p.specimen_from_cache = j.at("specimen_from_cache").get<bool>();
  p.specimen_checkpoint = j.at("specimen_checkpoint").get<std::string>();
  p.wall_s = j.at("wall_s").get<double>();
  return p;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out)
      throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

std::string history_csv(const std::vector<HistoryRow>& rows) {
  std::ostringstream out;
  out.precision(9);
  out << "time_s,phase,mean_height_m,mean_speed_m_per_s,solid_fraction,compactor_z_m,"
         "compactor_velocity_m_per_s,instrument_z_m,instrument_velocity_m_per_s,load_N,"
         "kinetic_energy_J\n";
  const auto cell = [&](double v) {
    if (std::isfinite(v))
      out << v;
  };
  for (const HistoryRow& h : rows) {
    out << h.time_s << ',' << h.phase << ',' << h.mean_height_m << ',' << h.mean_speed_m_per_s
        << ',';
    cell(h.solid_fraction);
    out << ',';
    cell(h.compactor_z_m);
    out << ',' << h.compactor_velocity_m_per_s << ',';
    cell(h.instrument_z_m);
    out << ',' << h.instrument_velocity_m_per_s << ',' << h.load_N << ',';
    cell(h.kinetic_energy_J);
    out << '\n';
  }
  return out.str();
}

SavedRun read_saved_run(const std::string& dir, TestKind kind) {
  return parse_saved_run(read_text(dir + "/" + kProgressFile), kind);
}

SavedRun parse_saved_run(const std::string& progress_text, TestKind kind) {
  const json saved = json::parse(progress_text);
  SavedRun run;
  run.progress = progress_from_json(saved, kind);
  run.vtk_every_steps = static_cast<std::uint64_t>(saved.value("vtk_every_steps", 0));
  return run;
}

void attach_run_directory(RunControl& control, const std::string& dir, TestKind kind,
                          std::uint64_t vtk_every_steps, double checkpoint_every_wall_s) {
  std::filesystem::create_directories(dir);
  control.checkpoint_dir = dir;
  control.checkpoint_every_wall_s = checkpoint_every_wall_s;
  if (vtk_every_steps > 0) {
    control.vtk_dir = dir + "/vtk";
    control.vtk_every_steps = vtk_every_steps;
  }
  control.save_progress = [dir, kind, vtk_every_steps](const ProcedureProgress& p) {
    write_atomically(dir + "/" + kHistoryFile, history_csv(p.history));
    json doc = progress_json(p, kind);
    doc["vtk_every_steps"] = vtk_every_steps;
    write_atomically(dir + "/" + kProgressFile, doc.dump() + "\n");
  };
}

}  // namespace wetbase::sim
