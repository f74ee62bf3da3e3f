// `wetbase fit` and `wetbase predict`: calibration from result records, predictions of
// target values with the table and the calibrated DEM path (the documents: calib_json.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "calib/targets.hpp"
#include "service/calib_json.hpp"
#include "service/commands.hpp"
#include "service/scene_json.hpp"

namespace wetbase::service {

namespace {

using nlohmann::json;

std::string default_table() {
  if (const char* d = std::getenv("WETBASE_TARGET_TABLE"); d && *d)
    return d;
  return WETBASE_DEFAULT_TARGET_TABLE;
}

constexpr const char* kFitUsage =
    "usage: wetbase fit --results FILE.jsonl [--table TARGETS.csv] [--out FIT.json] [--json]\n";
constexpr const char* kPredictUsage =
    "usage: wetbase predict --gn G --moisture-pct W [--fit FIT.json] [--table TARGETS.csv] "
    "[--json]\n"
    "       [--measured-deflection-um D --measured-dpi-mm-per-blow P]  (with --fit: the (tau, mu) "
    "set)\n";

struct FitOptions {
  std::string results, out_path, table_path = default_table();
  bool json_out = false;
};

FitOptions parse_fit_options(Args& args) {
  FitOptions o;
  args.value("--results", o.results);
  args.value("--out", o.out_path);
  args.value("--table", o.table_path);
  if (!args.positional().empty())
    throw std::invalid_argument("unexpected argument");
  if (o.results.empty())
    throw std::invalid_argument("--results FILE.jsonl is required");
  return o;
}

void print_fit(const json& fit) {
  std::printf("%s from %zu records (%d skipped), target table %s\n",
              fit["id"].get<std::string>().c_str(),
              fit["provenance"]["records_used"].get<std::size_t>(),
              fit["provenance"]["records_skipped"].get<int>(),
              fit["table"]["name"].get<std::string>().c_str());
  for (const char* test : {"lwd", "dcp"}) {
    if (!fit.contains(test))
      continue;
    const json& t = fit[test];
    std::printf(
        "  %s: %s, R^2 %.3f, residual rms %.3g, leave-one-out %.3g; scale %.3g, offset "
        "%.3g; GN = %.3f + %.4g / mu^2; w = %.3f + %.3g / tau + %.3g ln(1/tau)\n",
        test, t["fit"]["form"].get<std::string>().c_str(), t["fit"]["r_squared"].get<double>(),
        t["fit"]["residual_rms"].get<double>(), t["fit"]["leave_one_out_rms"].get<double>(),
        t["translation"]["scale"].get<double>(), t["translation"]["offset"].get<double>(),
        t["translation"]["gn_of_mu"]["gn0"].get<double>(),
        t["translation"]["gn_of_mu"]["gn1"].get<double>(),
        t["translation"]["moisture_of_tau"]["w0"].get<double>(),
        t["translation"]["moisture_of_tau"]["w1"].get<double>(),
        t["translation"]["moisture_of_tau"]["w2"].get<double>());
  }
}

struct PredictOptions {
  std::string fit_path, table_path = default_table();
  double gn = 0.0, w = 0.0;
  std::optional<Measured> measured;
  bool json_out = false;
};

PredictOptions parse_predict_options(Args& args) {
  std::string gn_text, w_text, measured_d_text, measured_p_text;
  PredictOptions o;
  args.value("--gn", gn_text);
  args.value("--moisture-pct", w_text);
  args.value("--fit", o.fit_path);
  args.value("--table", o.table_path);
  args.value("--measured-deflection-um", measured_d_text);
  args.value("--measured-dpi-mm-per-blow", measured_p_text);
  if (!args.positional().empty())
    throw std::invalid_argument("unexpected argument");
  if (measured_d_text.empty() != measured_p_text.empty())
    throw std::invalid_argument(
        "--measured-deflection-um and --measured-dpi-mm-per-blow go together");
  if (!measured_d_text.empty()) {
    if (o.fit_path.empty())
      throw std::invalid_argument("the measured values need --fit FIT.json");
    o.measured = Measured{parse_number("--measured-deflection-um", measured_d_text, 1e-3, 1e6),
                          parse_number("--measured-dpi-mm-per-blow", measured_p_text, 1e-3, 1e3)};
  }
  if (gn_text.empty() || w_text.empty())
    throw std::invalid_argument("--gn and --moisture-pct are required");
  // GN sums seven percentages passing / 100: at most 7. Moisture in % of dry mass.
  o.gn = parse_number("--gn", gn_text, 0.0, 7.0);
  o.w = parse_number("--moisture-pct", w_text, 0.0, 100.0);
  return o;
}

void print_prediction(const json& out) {
  const json& table = out["table"];
  std::printf("GN %.2f, moisture %.1f %%\n", out["gn"].get<double>(),
              out["moisture_pct"].get<double>());
  std::printf(
      "  target table %s: LWD deflection %.0f um (E_LWD %.0f MPa), DPI %.1f mm/blow; %s\n",
      table["target_table"].get<std::string>().c_str(), table["lwd"]["deflection_um"].get<double>(),
      table["lwd"]["modulus_MPa"].get<double>(), table["dcp"]["dpi_mm_per_blow"].get<double>(),
      table["validity"].get<std::string>().c_str());
  if (out.contains("consistent_parameters")) {
    const json& c = out["consistent_parameters"];
    std::printf(
        "  %zu (tau, mu) grid points reproduce the measured %.0f um and %.1f mm/blow "
        "within +/- %.0f um and %.2f mm/blow\n",
        c["points"].size(), c["measured_deflection_um"].get<double>(),
        c["measured_dpi_mm_per_blow"].get<double>(), c["tolerance_deflection_um"].get<double>(),
        c["tolerance_dpi_mm_per_blow"].get<double>());
  }
  const json& dem = out["dem"];
  if (!dem["available"].get<bool>()) {
    std::printf("  DEM path: %s\n", dem["reason"].get<std::string>().c_str());
    return;
  }
  for (const auto& [test, label, key] : {std::tuple{"lwd", "deflection um", "deflection_um"},
                                         std::tuple{"dcp", "DPI mm/blow", "dpi_mm_per_blow"}}) {
    const json& r = dem[test];
    if (!r.value("available", true)) {
      std::printf("  DEM %s: %s\n", test, r["reason"].get<std::string>().c_str());
      continue;
    }
    std::printf("  DEM %s (%s): %s %.3g at tau %.1f kPa, mu %.3f; %s\n", test,
                dem["fit_id"].get<std::string>().c_str(), label, r[key].get<double>(),
                r["suction_kPa"].get<double>(), r["friction"].get<double>(),
                r["validity"].get<std::string>().c_str());
  }
}

}  // namespace

int fit_command(const std::vector<std::string>& raw) {
  Args args(raw);
  const bool json_out = args.flag("--json");
  FitOptions o;
  try {
    o = parse_fit_options(args);
  } catch (const std::invalid_argument& e) {
    return input_error("fit", e, json_out, kFitUsage);
  }
  o.json_out = json_out;
  try {
    const calib::TablePath table = calib::table_path(calib::load_target_table(o.table_path));
    const ResultRecords records = parse_result_records(read_input_file(o.results), o.results);
    const json fit = fit_document(table, records, {o.results, o.table_path});
    if (!o.out_path.empty()) {
      std::ofstream out(o.out_path);
      out << fit.dump(2) << "\n";
      if (!out)
        throw std::runtime_error("cannot write " + o.out_path);
    }
    if (o.json_out)
      std::printf("%s\n", fit.dump().c_str());
    else
      print_fit(fit);
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "wetbase fit: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetbase fit: %s\n", e.what());
    return 1;
  }
}

int predict_command(const std::vector<std::string>& raw) {
  Args args(raw);
  const bool json_out = args.flag("--json");
  PredictOptions o;
  try {
    o = parse_predict_options(args);
  } catch (const std::invalid_argument& e) {
    return input_error("predict", e, json_out, kPredictUsage);
  }
  try {
    const calib::TablePath table = calib::table_path(calib::load_target_table(o.table_path));
    json fit;
    if (!o.fit_path.empty())
      fit = json::parse(read_input_file(o.fit_path));
    const json out =
        prediction_document(table, o.gn, o.w, o.fit_path.empty() ? nullptr : &fit, o.measured);
    if (json_out)
      std::printf("%s\n", out.dump().c_str());
    else
      print_prediction(out);
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "wetbase predict: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetbase predict: %s\n", e.what());
    return 1;
  }
}

}  // namespace wetbase::service
