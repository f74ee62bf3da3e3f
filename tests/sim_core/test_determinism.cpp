// Same scene + seed + thread count => same state; checkpoints restore bit-exactly; results do
// not depend on the thread count at all (forces are summed in a fixed order).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "sim_core/hash.hpp"
#include "sim_core/liquid_bridge.hpp"
#include "sim_core/moisture.hpp"
#include "sim_core/virtual_tests/named_scenes.hpp"
#include "tests/sim_core/fixtures.hpp"

using namespace wetbase::test;

namespace {

// 400 spheres stirred in a 75 mm cylinder (random velocities up to 1 m/s, so they collide at
// once) under a 2 kg disc pressing down on them, optionally wet: exercises pairs, walls, a
// body and moisture within a few thousand steps.
enum class Wetting { kDry, kSuction, kLiquidBridge };

SceneDef busy_scene(Wetting wetting, int threads) {
  SceneDef s = loose_cylinder_scene(mono10_mixture(), 400, 0.075, 11, 0.4);
  s.threads = threads;
  if (wetting == Wetting::kSuction)
    s.moisture = SuctionMoisture{20e3};
  if (wetting == Wetting::kLiquidBridge) {
    double min_radius = 1.0, max_radius = 0.0;
    for (const ParticleDef& p : s.particles) {
      min_radius = std::min(min_radius, p.radius_m);
      max_radius = std::max(max_radius, p.radius_m);
    }
    s.moisture = liquid_bridge_law(7.56, 2e-8, 0.0, min_radius, max_radius);
  }
  std::mt19937_64 rng(3);
  double top = 0.0;
  for (ParticleDef& p : s.particles) {
    const auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };
    p.velocity_m_per_s = {2 * u(), 2 * u(), 2 * u()};
    top = std::max(top, p.position_m.z + p.radius_m);
  }
  BodyDef lid;
  lid.name = "lid";
  lid.mass_kg = 2.0;
  lid.outer_radius_m = 0.07;
  lid.reference_z_m = top - 1e-4;  // resting on the top particle (2 % overlap)
  lid.velocity_z_m_per_s = -0.5;
  s.bodies = {lid};
  return s;
}

}  // namespace

TEST_CASE("identical runs give identical state hashes, on 1 and 2 threads",
          "[engine][determinism]") {
  for (Wetting wetting : {Wetting::kDry, Wetting::kSuction, Wetting::kLiquidBridge}) {
    INFO("wetting " << static_cast<int>(wetting));
    World a(busy_scene(wetting, 1)), b(busy_scene(wetting, 1)), c(busy_scene(wetting, 2));
    double max_lid_force = 0.0;
    for (int k = 0; k < 3000; ++k) {
      a.step();
      max_lid_force = std::max(max_lid_force, a.state().bodies[0].contact_force_z_N);
    }
    b.run_steps(3000);
    c.run_steps(3000);
    CHECK(a.state_hash() == b.state_hash());
    CHECK(a.state_hash() == c.state_hash());
    CHECK(a.contact_count() > 0);
    CHECK(a.state().neighbors.build_count > 1);  // the list was rebuilt during the run
    CHECK(max_lid_force > 0.0);                  // the lid has met the particles
  }
}

TEST_CASE("re-splitting the threads' work mid-run leaves the results bit-identical",
          "[engine][determinism]") {
  // The balancer re-splits the particles among threads whenever measured times say so; any
  // split must give the one-thread result, cross-pair histories and ghosts included.
  for (Wetting wetting : {Wetting::kDry, Wetting::kLiquidBridge}) {
    INFO("wetting " << static_cast<int>(wetting));
    World one(busy_scene(wetting, 1)), three(busy_scene(wetting, 3));
    const std::size_t n = one.particle_count();
    const auto split_after = [&](std::size_t expensive_begin, std::size_t expensive_end) {
      std::vector<double> rate(n, 1.0);
      for (std::size_t i = expensive_begin; i < expensive_end; ++i)
        rate[i] = 40.0;
      const std::vector<std::uint32_t> before = three.thread_block_begin();
      three.set_thread_cost_rates(rate);
      CHECK(three.thread_block_begin() != before);  // the split did move
    };
    one.run_steps(3000);
    three.run_steps(1000);
    split_after(0, n / 10);  // the first block shrinks to about a tenth's worth of particles
    three.run_steps(1000);
    split_after(n - n / 10, n);  // now the last one does
    three.run_steps(1000);
    CHECK(three.thread_block_begin().size() == 4);
    CHECK(one.state_hash() == three.state_hash());
  }
}

TEST_CASE("the balancer's timing window goes on across list builds", "[engine][determinism]") {
  // A list build re-splits by the work model alone. Were it to restart the window, a run whose
  // list is rebuilt more often than the window's length (a falling column: every 200 steps or
  // so) would never correct the model by the measured times.
  World two(busy_scene(Wetting::kDry, 2));
  const std::uint64_t builds_before = two.state().neighbors.build_count;
  constexpr std::uint64_t kSteps = 600;  // below the window's 1000 steps
  two.run_steps(kSteps);
  REQUIRE(two.state().neighbors.build_count > builds_before);  // the list was rebuilt
  CHECK(two.balance_window_steps() == kSteps);
  CHECK(two.thread_rebalance_count() == 0);
  // Setting the rates re-splits on purpose: the times measured so far are of the old rates.
  two.set_thread_cost_rates(std::vector<double>(two.particle_count(), 1.0));
  CHECK(two.balance_window_steps() == 0);
}

TEST_CASE("per-particle active skins leave out no pair that comes into contact",
          "[engine][determinism]") {
  // The force pass visits the listed pairs within the active skin, each particle's share set
  // by its speed; a run whose active skin is its whole Verlet skin (0.004 r_min, under the
  // default active skin) visits every listed pair, whose forces are those of all pairs. The
  // same motion, bit for bit, says the shares left out nothing that came into range (the state
  // hash cannot be compared: it includes the lists, which the skins make differ). The stirred
  // spheres move at up to 1 m/s, so the shares differ.
  for (int threads : {1, 2}) {
    INFO(threads << " thread(s)");
    World adaptive(busy_scene(Wetting::kDry, threads));
    SceneDef every_pair_scene = busy_scene(Wetting::kDry, 1);
    every_pair_scene.skin_fraction_of_min_radius = 0.004;
    World every_pair(every_pair_scene);
    bool shares_differed = false;
    for (int k = 0; k < 3000; ++k) {
      adaptive.step();
      const std::vector<double>& h = adaptive.active_half_skins_m();
      shares_differed =
          shares_differed || (!h.empty() && *std::max_element(h.begin(), h.end()) >
                                                *std::min_element(h.begin(), h.end()));
    }
    every_pair.run_steps(3000);
    CHECK(shares_differed);
    const State &a = adaptive.state(), &b = every_pair.state();
    CHECK(same_bits(a.position_m, b.position_m));
    CHECK(same_bits(a.velocity_m_per_s, b.velocity_m_per_s));
    CHECK(same_bits(a.angular_velocity_rad_per_s, b.angular_velocity_rad_per_s));
    CHECK(same_bits(a.cylinder_tangential_overlap_m, b.cylinder_tangential_overlap_m));
    CHECK(same_bits(a.bodies[0].z_m, b.bodies[0].z_m));
    CHECK(adaptive.active_pair_count() < adaptive.state().neighbors.size());
    const std::vector<double>& h = every_pair.active_half_skins_m();
    CHECK(*std::max_element(h.begin(), h.end()) == *std::min_element(h.begin(), h.end()));
  }
}

TEST_CASE("the neighbour list holds every pair within reach, built on any number of threads",
          "[engine][determinism]") {
  // Against the O(n^2) listing of all pairs i < j within reach, in (i, j) order, built on 1 to
  // 7 threads (7 leaves ranges of a few particles, 40 more threads than particles leave empty
  // ranges); a second build carries each surviving pair's history.
  const SceneDef scene = busy_scene(Wetting::kDry, 1);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const ParticleDef& p : scene.particles) {
    x.push_back(p.position_m);
    r.push_back(p.radius_m);
  }
  const double gap = 0.4 * *std::min_element(r.begin(), r.end());  // the default skin
  std::vector<std::uint32_t> first, second;
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    for (std::uint32_t j = i + 1; j < x.size(); ++j) {
      const double reach = r[i] + r[j] + gap;
      if (norm_sq(x[j] - x[i]) < reach * reach) {
        first.push_back(i);
        second.push_back(j);
      }
    }
  }
  INFO(first.size() << " pairs of " << x.size() << " particles");
  REQUIRE(first.size() > 100);  // enough pairs to test something
  for (int threads : {1, 2, 3, 7, 440}) {
    INFO(threads << " thread(s)");
    ThreadTeam team(static_cast<std::size_t>(threads));
    NeighborList list;
    build_neighbor_list(x, r, gap, list, team);
    CHECK(list.first == first);
    CHECK(list.second == second);
    for (std::size_t k = 0; k < list.size(); ++k)
      list.tangential_overlap_m[k] = Vec3{1e-6 * static_cast<double>(k), 0.0, 0.0};
    const NeighborList before = list;
    std::vector<Vec3> moved = x;
    moved[0].x += 0.5 * gap;  // some of particle 0's pairs may leave, the others stay
    build_neighbor_list(moved, r, gap, list, team);
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> history_before;
    for (std::size_t q = 0; q < before.size(); ++q)
      history_before[{before.first[q], before.second[q]}] = before.tangential_overlap_m[q].x;
    std::size_t carried = 0;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto it = history_before.find({list.first[k], list.second[k]});
      if (it == history_before.end()) {
        CHECK(list.tangential_overlap_m[k].x == 0.0);
      } else {
        CHECK(list.tangential_overlap_m[k].x == it->second);
        ++carried;
      }
    }
    CHECK(carried > 0);
  }
}

TEST_CASE("the split's cross pairs and ghosts are those of the listed pairs across blocks",
          "[engine][determinism]") {
  // What bench reports as the cost of the split, recounted from the list and the blocks.
  World one(busy_scene(Wetting::kDry, 1)), three(busy_scene(Wetting::kDry, 3));
  one.run_steps(500);
  three.run_steps(500);
  // On to a step at which the force pass visits cross pairs: in this loose, stirred scene the
  // pairs within the (narrow) active skin come and go.
  for (int k = 0; k < 5000 && three.active_cross_pair_count() == 0; ++k)
    three.step();
  CHECK(one.active_cross_pair_count() == 0);
  CHECK(one.ghost_count() == 0);
  const std::vector<std::uint32_t>& begin = three.thread_block_begin();
  const auto block_of = [&](std::uint32_t i) {
    return std::upper_bound(begin.begin(), begin.end(), i) - begin.begin() - 1;
  };
  const NeighborList& nl = three.state().neighbors;
  std::size_t listed_cross = 0;
  std::vector<bool> ghost(three.particle_count(), false);
  for (std::size_t k = 0; k < nl.size(); ++k) {
    if (block_of(nl.first[k]) != block_of(nl.second[k])) {
      ++listed_cross;
      ghost[nl.first[k]] = ghost[nl.second[k]] = true;
    }
  }
  CHECK(three.ghost_count() ==
        static_cast<std::size_t>(std::count(ghost.begin(), ghost.end(), true)));
  // The force pass visits the cross pairs within the active skin: some, not more than listed.
  CHECK(three.active_cross_pair_count() > 0);
  CHECK(three.active_cross_pair_count() <= listed_cross);
  CHECK(three.active_cross_pair_count() < three.active_pair_count());
}

TEST_CASE("a restored checkpoint continues bit-identically", "[engine][determinism][checkpoint]") {
  for (Wetting wetting : {Wetting::kDry, Wetting::kSuction, Wetting::kLiquidBridge}) {
    INFO("wetting " << static_cast<int>(wetting));
    const std::string path =
        scratch_path("wetting-" + std::to_string(static_cast<int>(wetting)) + ".ckpt");
    World original(busy_scene(wetting, 2));
    original.run_steps(1500);
    original.save_checkpoint(path);
    original.run_steps(1500);

    World restored(busy_scene(wetting, 1));  // another thread count, a fresh world
    restored.load_checkpoint(path);
    CHECK(restored.state().step == 1500);
    restored.run_steps(1500);
    CHECK(restored.state_hash() == original.state_hash());
    std::filesystem::remove(path);
  }
}

TEST_CASE("damaged or mismatched checkpoints are refused with a reason", "[engine][checkpoint]") {
  const std::string path = scratch_path("bad.ckpt");
  World w(busy_scene(Wetting::kDry, 1));
  w.run_steps(10);
  w.save_checkpoint(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x5a');
  }
  World target(busy_scene(Wetting::kDry, 1));
  const std::uint64_t before = target.state_hash();
  CHECK_THROWS_WITH(target.load_checkpoint(path), Catch::Contains("checksum"));
  CHECK(target.state_hash() == before);  // a refused checkpoint leaves the world untouched

  w.save_checkpoint(path);
  SceneDef other = busy_scene(Wetting::kDry, 1);
  other.particles.pop_back();
  World smaller(other);
  CHECK_THROWS_WITH(smaller.load_checkpoint(path), Catch::Contains("particles"));
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(smaller.load_checkpoint(path), Catch::Contains("cannot open"));
}

namespace {

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes the bytes back with the trailer (FNV-1a of all before it) recomputed, so the file
// passes the checksum and the reader's later checks are reached.
void write_signed(const std::string& path, std::vector<char> data) {
  data.resize(data.size() - sizeof(std::uint64_t));
  Fnv1a h;
  h.bytes(data.data(), data.size());
  const char* trailer = reinterpret_cast<const char*>(&h.h);
  data.insert(data.end(), trailer, trailer + sizeof h.h);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(data.data(), static_cast<std::streamsize>(data.size()));
}

}  // namespace

TEST_CASE("checkpoints refused after reading starts leave the world untouched",
          "[engine][checkpoint]") {
  const std::string good = scratch_path("good.ckpt"), bad = scratch_path("tampered.ckpt");
  World w(busy_scene(Wetting::kDry, 1));
  w.run_steps(10);
  w.save_checkpoint(good);
  const std::vector<char> bytes = read_bytes(good);
  // The re-signing is the format's: the unmodified file signed again is the same file.
  write_signed(bad, bytes);
  REQUIRE(read_bytes(bad) == bytes);

  World target(busy_scene(Wetting::kDry, 1));
  target.run_steps(3);
  const std::uint64_t before = target.state_hash();
  const auto refused = [&](const std::string& path, const char* reason) {
    INFO("expected refusal: " << reason);
    CHECK_THROWS_WITH(target.load_checkpoint(path), Catch::Contains(reason));
    CHECK(target.state_hash() == before);
    CHECK(target.state().step == 3);
  };
  // Layout: 16 bytes of magic, a u32 format version, the engine version (u64 length and text),
  // u64 particle count, u64 body count, then the state.
  std::uint64_t text_length;
  std::memcpy(&text_length, bytes.data() + 20, sizeof text_length);
  const std::size_t count_at = 28 + text_length, bodies_at = count_at + 8;

  std::vector<char> b = bytes;
  b.resize(10);
  std::ofstream(bad, std::ios::binary | std::ios::trunc).write(b.data(), 10);
  refused(bad, "too short");

  b = bytes;
  b[0] = 'X';
  write_signed(bad, b);
  refused(bad, "not a wetbase checkpoint");

  b = bytes;
  b[16] = 2;  // format version 2
  write_signed(bad, b);
  refused(bad, "format version 2, this build reads 1");

  b = bytes;
  b[count_at] = static_cast<char>(b[count_at] + 1);
  write_signed(bad, b);
  refused(bad, "particles, the scene 400");

  b = bytes;
  b[bodies_at] = static_cast<char>(b[bodies_at] + 1);
  write_signed(bad, b);
  refused(bad, "bodies, the scene");

  // Scenes that differ in one particle's radius or material: the whole state is read, then
  // refused.
  for (int field = 0; field < 2; ++field) {
    SceneDef other = busy_scene(Wetting::kDry, 1);
    if (field == 0)
      other.particles[7].radius_m *= 1.001;
    else
      other.particles[7].material = 1;
    World different(other);
    different.run_steps(3);
    const std::uint64_t different_before = different.state_hash();
    CHECK_THROWS_WITH(different.load_checkpoint(good), Catch::Contains("radii or materials"));
    CHECK(different.state_hash() == different_before);
  }
  // The good file still loads into the target, which then holds its state.
  target.load_checkpoint(good);
  CHECK(target.state_hash() == w.state_hash());
}
