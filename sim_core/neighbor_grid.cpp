#include "sim_core/neighbor_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wetbase::sim {

namespace {

// Uniform cell grid over the particles' bounding box; cell edge >= the largest interaction
// distance, so neighbours lie in the 27 surrounding cells.
struct CellGrid {
  Vec3 origin;
  double inv_cell = 0.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::uint32_t> cell_start;  // size cells + 1
  std::vector<std::uint32_t> particles;   // particle ids sorted by cell, ascending within a cell

  int clamp_axis(double coordinate, double origin_axis, int cells) const {
    const int c = static_cast<int>(std::floor((coordinate - origin_axis) * inv_cell));
    return std::clamp(c, 0, cells - 1);
  }
};

CellGrid make_grid(const std::vector<Vec3>& position_m, double cell_m) {
  CellGrid grid;
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  Vec3 hi{-lo.x, -lo.y, -lo.z};
  for (const Vec3& p : position_m) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  // Cap the cell count at a few per particle so that a stray particle far away cannot make the
  // grid huge: cells then grow, which only costs more distance checks.
  const std::size_t max_cells = 8 * position_m.size() + 64;
  for (;;) {
    const auto cells_along = [&](double extent) {
      return std::max(1, static_cast<int>(std::ceil(extent / cell_m + 1e-9)));
    };
    grid.nx = cells_along(hi.x - lo.x);
    grid.ny = cells_along(hi.y - lo.y);
    grid.nz = cells_along(hi.z - lo.z);
    const double total = static_cast<double>(grid.nx) * grid.ny * grid.nz;
    if (total <= static_cast<double>(max_cells))
      break;
    cell_m *= std::cbrt(total / static_cast<double>(max_cells)) * 1.01;
  }
  grid.origin = lo;
  grid.inv_cell = 1.0 / cell_m;

  const std::size_t cell_count = static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz;
  std::vector<std::uint32_t> cell_of(position_m.size());
  grid.cell_start.assign(cell_count + 1, 0);
  for (std::size_t i = 0; i < position_m.size(); ++i) {
    const Vec3& p = position_m[i];
    const int cx = grid.clamp_axis(p.x, lo.x, grid.nx);
    const int cy = grid.clamp_axis(p.y, lo.y, grid.ny);
    const int cz = grid.clamp_axis(p.z, lo.z, grid.nz);
    cell_of[i] = static_cast<std::uint32_t>((cz * grid.ny + cy) * grid.nx + cx);
    ++grid.cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cell_count; ++c)
    grid.cell_start[c + 1] += grid.cell_start[c];
  grid.particles.resize(position_m.size());
  std::vector<std::uint32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (std::size_t i = 0; i < position_m.size(); ++i) {
    grid.particles[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  return grid;
}

}  // namespace

void build_neighbor_list(const std::vector<Vec3>& position_m, const std::vector<double>& radius_m,
                         double listed_gap_m, NeighborList& list, ThreadTeam& team) {
  const std::size_t n = position_m.size();
  if (n >= NeighborList::kSecondFlag)
    throw std::length_error("too many particles");
  double max_radius = 0.0;
  for (double r : radius_m)
    max_radius = std::max(max_radius, r);
  const CellGrid grid = make_grid(position_m, 2.0 * max_radius + listed_gap_m);

  // Candidate pairs per particle, j > i, sorted by j so the list is ordered by (i, j). Each
  // thread searches a range of first particles into lists of its own, joined in range order:
  // the same list on any number of threads. (In the report's drop the list is rebuilt every
  // 200 steps or so, and a search on one thread alone kept the other waiting:
  // docs/decisions.md#parallel-list-search.)
  const std::size_t chunks = team.size();
  std::vector<std::vector<std::uint32_t>> chunk_first(chunks);
  std::vector<std::vector<std::uint32_t>> chunk_second(chunks);
  const std::size_t expected = (list.first.size() + n) / chunks;
  const auto search = [&](std::size_t c) {
    const auto begin = static_cast<std::uint32_t>(n * c / chunks);
    const auto end = static_cast<std::uint32_t>(n * (c + 1) / chunks);
    std::vector<std::uint32_t>& firsts = chunk_first[c];
    std::vector<std::uint32_t>& seconds = chunk_second[c];
    firsts.reserve(expected);
    seconds.reserve(expected);
    std::vector<std::uint32_t> partners;
    for (std::uint32_t i = begin; i < end; ++i) {
      const Vec3& pi = position_m[i];
      const int cx = grid.clamp_axis(pi.x, grid.origin.x, grid.nx);
      const int cy = grid.clamp_axis(pi.y, grid.origin.y, grid.ny);
      const int cz = grid.clamp_axis(pi.z, grid.origin.z, grid.nz);
      partners.clear();
      for (int z = std::max(0, cz - 1); z <= std::min(grid.nz - 1, cz + 1); ++z) {
        for (int y = std::max(0, cy - 1); y <= std::min(grid.ny - 1, cy + 1); ++y) {
          for (int x = std::max(0, cx - 1); x <= std::min(grid.nx - 1, cx + 1); ++x) {
            const std::size_t cell = static_cast<std::size_t>((z * grid.ny + y) * grid.nx + x);
            for (std::uint32_t k = grid.cell_start[cell]; k < grid.cell_start[cell + 1]; ++k) {
              const std::uint32_t j = grid.particles[k];
              if (j <= i)
                continue;
              const double reach = radius_m[i] + radius_m[j] + listed_gap_m;
              if (norm_sq(position_m[j] - pi) < reach * reach)
                partners.push_back(j);
            }
          }
        }
      }
      std::sort(partners.begin(), partners.end());
      for (std::uint32_t j : partners) {
        firsts.push_back(i);
        seconds.push_back(j);
      }
    }
  };
  team.run(search);
  std::vector<std::uint32_t> new_first, new_second;
  {
    std::size_t total = 0;
    for (const auto& f : chunk_first)
      total += f.size();
    new_first.reserve(total);
    new_second.reserve(total);
    for (std::size_t c = 0; c < chunk_first.size(); ++c) {
      new_first.insert(new_first.end(), chunk_first[c].begin(), chunk_first[c].end());
      new_second.insert(new_second.end(), chunk_second[c].begin(), chunk_second[c].end());
    }
  }

  // Carry history: both lists are sorted by (i, j), so one merge pass finds surviving pairs.
  std::vector<Vec3> new_history(new_first.size());
  {
    std::size_t old_k = 0;
    const std::size_t old_n = list.first.size();
    for (std::size_t k = 0; k < new_first.size(); ++k) {
      const auto key = [](std::uint32_t a, std::uint32_t b) {
        return (static_cast<std::uint64_t>(a) << 32) | b;
      };
      const std::uint64_t want = key(new_first[k], new_second[k]);
      while (old_k < old_n && key(list.first[old_k], list.second[old_k]) < want)
        ++old_k;
      if (old_k < old_n && key(list.first[old_k], list.second[old_k]) == want) {
        new_history[k] = list.tangential_overlap_m[old_k];
      }
    }
  }

  list.first = std::move(new_first);
  list.second = std::move(new_second);
  list.tangential_overlap_m = std::move(new_history);
  const std::size_t pairs = list.first.size();

  // Incidence CSR; pair indices arrive in ascending order for every particle.
  list.incidence_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k) {
    ++list.incidence_offset[list.first[k] + 1];
    ++list.incidence_offset[list.second[k] + 1];
  }
  for (std::size_t p = 0; p < n; ++p)
    list.incidence_offset[p + 1] += list.incidence_offset[p];
  list.incidence.resize(2 * pairs);
  std::vector<std::uint32_t> fill(list.incidence_offset.begin(), list.incidence_offset.end() - 1);
  for (std::uint32_t k = 0; k < pairs; ++k) {
    list.incidence[fill[list.first[k]]++] = k;
    list.incidence[fill[list.second[k]]++] = k | NeighborList::kSecondFlag;
  }

  list.position_at_build_m = position_m;
  list.listed_gap_m = listed_gap_m;
  ++list.build_count;
}

}  // namespace wetbase::sim
