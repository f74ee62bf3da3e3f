// Checkpoint file layout (little-endian, as written by x86-64 / aarch64):
//   char[16] magic "WETBASE-CKPT\0\0\0\0", u32 format version, string engine version,
//   u64 particle count, u64 body count, then the state (with the radii and materials that
//   verify the scene) in the order of transfer() below, then a u64 trailer = FNV-1a hash of
//   everything before it.
// The file is written to PATH.tmp and renamed, so a crash never leaves a torn checkpoint.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sim_core/hash.hpp"
#include "sim_core/version.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

namespace {

constexpr char kMagic[16] = "WETBASE-CKPT";
constexpr std::uint32_t kFormatVersion = 1;

// Writer and Reader share one interface, so transfer() below lists the state's fields once
// for both directions and a saved field can never be missing from the load.
class Writer {
 public:
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    buffer_.insert(buffer_.end(), c, c + n);
  }
  template <class T>
  void pod(const T& v) {
    bytes(&v, sizeof v);
  }
  void flag(const bool& v) { pod<std::uint8_t>(v ? 1 : 0); }
  template <class T>
  void vec(const std::vector<T>& v, std::size_t = SIZE_MAX) {
    pod<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  // The padded sums as the Vec3s they hold (24 bytes each): the file does not change with the
  // sums' layout in memory.
  void vec(const std::vector<PaddedVec3>& v, std::size_t expected = SIZE_MAX) {
    vec(std::vector<Vec3>(v.begin(), v.end()), expected);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  void rng(const std::mt19937_64& r) {
    std::ostringstream text;
    text << r;
    str(text.str());
  }
  const std::vector<char>& buffer() const { return buffer_; }

 private:
  std::vector<char> buffer_;
};

class Reader {
 public:
  Reader(std::vector<char> data, std::string path)
      : data_(std::move(data)), path_(std::move(path)) {}
  void bytes(void* p, std::size_t n) {
    if (n > data_.size() - offset_)
      fail("truncated file");
    std::memcpy(p, data_.data() + offset_, n);
    offset_ += n;
  }
  template <class T>
  void pod(T& v) {
    bytes(&v, sizeof v);
  }
  template <class T>
  T pod() {
    T v;
    bytes(&v, sizeof v);
    return v;
  }
  void flag(bool& v) { v = pod<std::uint8_t>() != 0; }
  // `expected` (when given) is the only length accepted.
  template <class T>
  void vec(std::vector<T>& v, std::size_t expected = SIZE_MAX) {
    const auto n = pod<std::uint64_t>();
    if (expected != SIZE_MAX && n != expected)
      fail("array size mismatch");
    if (n > (data_.size() - offset_) / sizeof(T))
      fail("truncated file");
    v.resize(n);
    bytes(v.data(), n * sizeof(T));
  }
  void vec(std::vector<PaddedVec3>& v, std::size_t expected = SIZE_MAX) {
    std::vector<Vec3> stored;
    vec(stored, expected);
    v.assign(stored.begin(), stored.end());
  }
  void str(std::string& s) {
    const auto n = pod<std::uint64_t>();
    if (n > data_.size() - offset_)
      fail("truncated file");
    s.assign(n, '\0');
    bytes(s.data(), n);
  }
  void rng(std::mt19937_64& r) {
    std::string text;
    str(text);
    std::istringstream in(text);
    in >> r;
    if (!in)
      fail("bad random-number state");
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("checkpoint " + path_ + ": " + why);
  }

 private:
  std::vector<char> data_;
  std::size_t offset_ = 0;
  std::string path_;
};

// Every field of the state, in file order, with the particles' radii and materials (checked
// against the scene on load). StateT is `const State` when writing.
template <class Io, class StateT, class Radii, class Materials>
void transfer(Io& io, StateT& s, std::size_t n, Radii& radius, Materials& material) {
  io.pod(s.time_s);
  io.pod(s.step);
  io.rng(s.rng);
  io.vec(s.position_m, n);
  io.vec(s.velocity_m_per_s, n);
  io.vec(s.angular_velocity_rad_per_s, n);
  io.vec(s.force_N, n);
  io.vec(s.torque_N_m, n);
  io.vec(s.floor_tangential_overlap_m, n);
  io.vec(s.cylinder_tangential_overlap_m, n);
  for (auto& history : s.body_tangential_overlap_m) {
    io.vec(history, n);
  }
  io.vec(radius, n);
  io.vec(material, n);
  for (auto& b : s.bodies) {
    io.pod(b.z_m);
    io.pod(b.velocity_z_m_per_s);
    io.pod(b.contact_force_z_N);
    io.pod(b.load_N);
    io.flag(b.held);
  }
  auto& nl = s.neighbors;
  io.vec(nl.first);
  io.vec(nl.second, nl.first.size());
  io.vec(nl.tangential_overlap_m, nl.first.size());
  io.vec(nl.incidence_offset, n + 1);
  io.vec(nl.incidence, 2 * nl.first.size());
  io.vec(nl.position_at_build_m, n);
  io.pod(nl.listed_gap_m);
  io.pod(nl.build_count);
}

std::uint64_t fnv1a(const char* p, std::size_t n) {
  Fnv1a h;
  h.bytes(p, n);
  return h.h;
}

}  // namespace

void World::save_checkpoint(const std::string& path) const {
  Writer w;
  w.bytes(kMagic, sizeof kMagic);
  w.pod(kFormatVersion);
  w.str(kVersion);
  w.pod<std::uint64_t>(particle_count());
  w.pod<std::uint64_t>(state_.bodies.size());
  transfer(w, state_, particle_count(), model_.radius_m, model_.material);
  const std::uint64_t trailer = fnv1a(w.buffer().data(), w.buffer().size());
  w.pod(trailer);

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(w.buffer().data(), static_cast<std::streamsize>(w.buffer().size()));
    out.flush();
    if (!out)
      throw std::runtime_error("checkpoint " + path + ": cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("checkpoint " + path + ": cannot rename " + tmp);
  }
}

void World::load_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("checkpoint " + path + ": cannot open");
  std::vector<char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.size() < sizeof kMagic + sizeof(std::uint64_t)) {
    throw std::runtime_error("checkpoint " + path + ": too short");
  }
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - sizeof stored, sizeof stored);
  if (fnv1a(data.data(), data.size() - sizeof stored) != stored) {
    throw std::runtime_error("checkpoint " + path + ": checksum mismatch (corrupt file)");
  }
  Reader r(std::move(data), path);
  char magic[16];
  r.bytes(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0)
    r.fail("not a wetbase checkpoint");
  const auto version = r.pod<std::uint32_t>();
  if (version != kFormatVersion) {
    r.fail("format version " + std::to_string(version) + ", this build reads " +
           std::to_string(kFormatVersion));
  }
  std::string engine_version;
  r.str(engine_version);  // informational
  const auto n = r.pod<std::uint64_t>();
  const auto bodies = r.pod<std::uint64_t>();
  if (n != particle_count()) {
    r.fail("holds " + std::to_string(n) + " particles, the scene " +
           std::to_string(particle_count()));
  }
  if (bodies != state_.bodies.size()) {
    r.fail("holds " + std::to_string(bodies) + " bodies, the scene " +
           std::to_string(state_.bodies.size()));
  }
  std::vector<double> radius;
  std::vector<std::uint32_t> material;
  State s = state_;  // filled completely before it replaces the current state
  transfer(r, s, n, radius, material);
  if (radius != model_.radius_m || material != model_.material) {
    r.fail("particle radii or materials differ from the scene's");
  }
  NeighborList& nl = s.neighbors;
  for (std::size_t k = 0; k < nl.first.size(); ++k) {
    if (nl.first[k] >= n || nl.second[k] >= n)
      r.fail("neighbour index out of range");
  }
  for (std::size_t p = 0; p < n; ++p) {
    if (nl.incidence_offset[p] > nl.incidence_offset[p + 1] ||
        nl.incidence_offset[p + 1] > nl.incidence.size()) {
      r.fail("incidence offsets out of range");
    }
  }
  for (std::uint32_t e : nl.incidence) {
    if ((e & ~NeighborList::kSecondFlag) >= nl.first.size())
      r.fail("incidence out of range");
  }
  state_ = std::move(s);
  // A list built for another interaction range (different moisture law or skin) is rebuilt;
  // the history of the pairs it keeps is carried over as at any rebuild.
  rebuild_pending_ = state_.neighbors.listed_gap_m != model_.moisture_range_m + model_.skin_m;
  if (rebuild_pending_)
    rebuild_neighbors();
  else
    prepare_pair_pass();
}

}  // namespace wetbase::sim
