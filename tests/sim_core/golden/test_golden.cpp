// Golden data (tests/sim_core/golden/README.md): the forces and torques of a committed
// configuration of 300 spheres with a floor, a cylinder, a plate and a cone-rod, under each
// moisture law, at t = 0 and after 20 steps, against the committed values. A failure names the
// law that moved, the quantity, the particle and how far. Engine headers only: this file is
// built into wetbase_engine_tests, which links wetbase_sim_core alone.
#include <catch2/catch.hpp>
#include <string>

#include "tests/sim_core/golden/golden.hpp"

using namespace wetbase::golden;

namespace {

const std::string kGoldenDir = WETBASE_SOURCE_DIR "/tests/sim_core/golden/";

const Configuration& configuration() {
  static const Configuration c = read_configuration(kGoldenDir + "configuration.txt");
  return c;
}

LawRecord committed(Law law) {
  return read_record(kGoldenDir + law_name(law) + ".txt", law);
}

void check_law(Law law) {
  const Comparison cmp =
      compare(committed(law), evaluate(configuration(), law), configuration().scene);
  INFO("golden law '" << law_name(law) << "': largest difference " << cmp.max_relative()
                      << " of its quantity's largest value, tolerance " << kRelativeTolerance
                      << " (regenerate with scripts/regen-golden.sh only if the change is meant)\n"
                      << cmp.describe());
  REQUIRE(cmp.structure_error.empty());
  CHECK(cmp.values() == 2 * (6 * configuration().scene.particles.size() + 2));
  CHECK(cmp.within(kRelativeTolerance));
  // Within the tolerance but not bit for bit: worth knowing (another libm or compiler), not a
  // failure (README.md, "Tolerance").
  if (cmp.within(kRelativeTolerance) && cmp.differing() > 0)
    WARN("golden law '" << law_name(law) << "': " << cmp.differing() << " of " << cmp.values()
                        << " values differ in bits, within the tolerance\n"
                        << cmp.describe());
}

}  // namespace

TEST_CASE("golden: dry law forces and torques match the committed values", "[engine][golden]") {
  check_law(Law::kDry);
}

TEST_CASE("golden: exponential law forces and torques match the committed values",
          "[engine][golden]") {
  check_law(Law::kExponential);
}

TEST_CASE("golden: suction law forces and torques match the committed values", "[engine][golden]") {
  check_law(Law::kSuction);
}

TEST_CASE("golden: liquid-bridge law forces and torques match the committed values",
          "[engine][golden]") {
  check_law(Law::kLiquidBridge);
}

TEST_CASE("golden: the configuration holds every kind of contact", "[engine][golden]") {
  // So that the files test every term: pairs, floor, cylinder and both bodies in contact at
  // t = 0, every particle moving and spinning, and for each wet law pairs that attract across
  // a gap.
  const Configuration& c = configuration();
  REQUIRE(c.scene.particles.size() == 300);
  REQUIRE(c.scene.bodies.size() == 2);
  for (const ParticleDef& p : c.scene.particles) {
    CHECK(norm_sq(p.velocity_m_per_s) > 0.0);
    CHECK(norm_sq(p.angular_velocity_rad_per_s) > 0.0);
  }
  for (Law law : kLaws) {
    INFO("law " << law_name(law));
    const World w(scene_for(c, law, 1));
    const ContactCounts counts = count_contacts(w);
    CHECK(counts.pairs >= 500);
    CHECK(counts.floor >= 20);
    CHECK(counts.cylinder >= 20);
    CHECK(counts.body[0] >= 5);  // the plate
    CHECK(counts.body[1] >= 5);  // the cone-rod
    if (law != Law::kDry)
      CHECK(counts.moist_gaps >= 100);
  }
}

TEST_CASE("golden: three threads give the one-thread values bit for bit", "[engine][golden]") {
  for (Law law : kLaws) {
    INFO("law " << law_name(law));
    const Comparison cmp = compare(evaluate(configuration(), law, 1),
                                   evaluate(configuration(), law, 3), configuration().scene);
    INFO(cmp.describe());
    CHECK(cmp.structure_error.empty());
    CHECK(cmp.differing() == 0);
  }
}

TEST_CASE("golden: a small change of any law's coefficient fails the comparison",
          "[engine][golden]") {
  // The tolerance is not so loose that a real change of a law passes (README.md).
  for (const Perturbation& p : perturbations()) {
    INFO(p.coefficient << " times 1 + " << p.relative << " (" << law_name(p.law) << " law)");
    Configuration changed = configuration();
    p.apply(changed, p.relative);
    const Comparison cmp = compare(committed(p.law), evaluate(changed, p.law), changed.scene);
    INFO(cmp.describe());
    CHECK_FALSE(cmp.within(kRelativeTolerance));
  }
}
