#include <chrono>
#include <cstdio>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "service/summary.hpp"

namespace wetbase::service {

namespace {

constexpr const char* kRunUsage = "usage: wetbase run SCENE.json [--until SECONDS] [--json]\n";

// A scene that is not valid: "wetbase run: invalid scene: FIELD: MESSAGE" (and with --json the
// error object), exit 2.
int invalid_scene(bool json_out, const std::string& field, const std::string& message) {
  if (json_out) {
    std::printf("%s\n",
                nlohmann::json{{"error", {{"field", field}, {"message", message}}}}.dump().c_str());
  }
  std::fprintf(stderr, "wetbase run: invalid scene: %s: %s\n", field.c_str(), message.c_str());
  return 2;
}

void print_run(const sim::World& world, const nlohmann::json& out) {
  std::printf("t = %.6g s after %llu steps of %.4g s (automatic estimate %.4g s)\n", world.time_s(),
              static_cast<unsigned long long>(world.state().step), world.time_step_s(),
              world.model().stable_step.time_step_s);
  std::printf("particles %zu, contacts %zu, kinetic energy %.6g J, wall time %.3f s\n",
              world.particle_count(), world.contact_count(), world.kinetic_energy_J(),
              out["wall_time_s"].get<double>());
  for (const auto& b : out["bodies"]) {
    std::printf("body %s: z = %.6g m, vz = %.6g m/s\n", b["name"].get<std::string>().c_str(),
                b["z_m"].get<double>(), b["velocity_z_m_per_s"].get<double>());
  }
  std::printf("state hash %s\n", out["state_hash"].get<std::string>().c_str());
}

}  // namespace

int run_command(const std::vector<std::string>& raw) {
  Args args(raw);
  const bool json_out = args.flag("--json");
  std::string until_text;
  RunSpec spec;
  try {
    args.value("--until", until_text);
    const std::vector<std::string> files = args.positional();
    if (files.size() != 1)
      throw std::invalid_argument("expected one SCENE.json");
    // The scene's errors first (its file), then --until's.
    try {
      spec = parse_run_spec_text(read_input_file(files[0]));
    } catch (const InputError& e) {
      return invalid_scene(json_out, e.field(), e.what() + e.field().size() + 2);
    } catch (const sim::SceneError& e) {
      return invalid_scene(json_out, e.field(), e.what() + e.field().size() + 2);
    } catch (const std::invalid_argument& e) {
      return invalid_scene(json_out, "(scene)", e.what());
    }
    if (!until_text.empty())
      spec.duration_s = parse_number("--until", until_text, 0.0, 1e4);
  } catch (const std::invalid_argument& e) {
    return input_error("run", e, json_out, kRunUsage);
  }
  try {
    sim::World world(spec.scene);
    const auto start = std::chrono::steady_clock::now();
    world.run_until(spec.duration_s);
    nlohmann::json out = world_summary(world, spec.output_particles);
    out["wall_time_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (json_out)
      std::printf("%s\n", out.dump().c_str());
    else
      print_run(world, out);
    return 0;
  } catch (const sim::SceneError& e) {
    return invalid_scene(json_out, e.field(), e.what() + e.field().size() + 2);
  } catch (const sim::SimulationError& e) {
    if (json_out)
      std::printf("%s\n", nlohmann::json{{"error", {{"message", e.what()}}}}.dump().c_str());
    std::fprintf(stderr, "wetbase run: simulation stopped: %s\n", e.what());
    return 1;
  }
}

}  // namespace wetbase::service
