// Boundary regions of a scene (scene.boundaries): which particles each region holds, the
// velocity it prescribes, and what it measures (reaction and displacement). Kept apart from the
// solver's step so that a specimen's supports are one small piece: the solver calls apply()
// after each half kick and read() for a history row.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "ikspes/scene.hpp"
#include "ikspes/solver.hpp"

namespace ikspes::detail {

class BoundaryConditions {
 public:
  BoundaryConditions() = default;
  // Each particle belongs to the first region whose box holds its (initial) position; a far-field
  // boundary particle (state boundary outside every fixed or velocity region) belongs to none.
  // Throws InputError naming boundaries[k].region if a region holds no particle.
  BoundaryConditions(const Scene& scene, std::span<const double> x, std::span<const double> y,
                     std::span<const std::uint8_t> state);

  bool empty() const { return specs_.empty(); }
  // The particle's velocity is (at least partly) prescribed: it is integrated but not held.
  bool constrained(std::size_t i) const {
    return !region_.empty() && region_[i] >= 0 &&
           specs_[static_cast<std::size_t>(region_[i])].kind != BoundaryKind::Free;
  }
  // Sets the prescribed velocity components of every constrained particle to their value at t.
  void apply(double t, std::span<double> vx, std::span<double> vy) const;
  // Per region: the sum of m a over its particles that still interact (mark != 0), i.e. the
  // force the rest of the body exerts on the region, per unit thickness [N/m], and the mean
  // displacement of its particles [m].
  std::vector<RegionReading> read(std::span<const double> m, std::span<const double> ax,
                                  std::span<const double> ay, std::span<const double> ux,
                                  std::span<const double> uy, std::span<const double> mark) const;

 private:
  std::vector<BoundarySpec> specs_;
  std::vector<std::int32_t> region_;                 // per particle; -1 = none
  std::vector<std::vector<std::uint32_t>> members_;  // per region, ascending
};

// Elastic strain energy per unit thickness [J/m] of the particles with include[i] != 0:
// sum V_i (p^2 / (2K) + S:S / (4G)) (plane strain, S with its zz component), V_i = m_i / rho_i.
double strain_energy(std::span<const double> m, std::span<const double> rho,
                     std::span<const double> sxx, std::span<const double> syy,
                     std::span<const double> szz, std::span<const double> sxy, double K, double G,
                     std::span<const std::uint8_t> include, int threads);

}  // namespace ikspes::detail
