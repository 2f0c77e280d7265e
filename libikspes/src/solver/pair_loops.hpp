// The pair iteration of the updated-Lagrangian step (SPEC §1-§2) and the pair terms both of its
// loops share. Determinism: every loop is a per-particle gather over the neighbour list in
// ascending order, writing only its own particle.
#pragma once

#include <cmath>
#include <cstdint>

#include "ikspes/kernel.hpp"
#include "state.hpp"

namespace ikspes::detail {

// Calls f(k, j, dx, dy, r2, w) for each neighbour j of i inside the support whose pair mark
// w = xi_ij = recv_i send_j is not zero (SPEC §2: a broken pair neither sends nor receives);
// k is the pair's place in the neighbour list (the index into the pair cache `gf`).
// Every pair it skips gets gf[k] = 0 here, so the cache needs no clearing pass.
template <typename K, typename F>
inline void for_each_pair(Solver::State& s, const KernelEval<K>& kern, Index i, F&& f) {
  const double xi = s.x[i], yi = s.y[i], ri = s.recv[i];
  const auto& list = s.nbr.list();
  const std::uint32_t end = list.offsets[i + 1];
  for (std::uint32_t k = list.offsets[i]; k < end; ++k) {
    const Index j = list.indices[k];
    const double dx = xi - s.x[j], dy = yi - s.y[j];
    const double r2 = dx * dx + dy * dy;
    const double w = ri * s.send[j];
    if (r2 >= kern.support2 || w == 0.0) {
      s.gf[k] = 0.0;
      continue;
    }
    f(k, j, dx, dy, r2, w);
  }
}

// The pairs the rates loop found, again, with their cached gradient factor (gf[k] != 0: inside
// the support, mark not 0 when the rates were computed). Positions have not moved since, so
// the factor is exactly the one the rates used. Fracture may have broken pairs in between: the
// mark is tested again.
template <typename F>
inline void for_each_cached_pair(const Solver::State& s, Index i, F&& f) {
  const double xi = s.x[i], yi = s.y[i], ri = s.recv[i];
  const auto& list = s.nbr.list();
  const std::uint32_t end = list.offsets[i + 1];
  for (std::uint32_t k = list.offsets[i]; k < end; ++k) {
    const double g = s.gf[k];
    if (g == 0.0) continue;
    const Index j = list.indices[k];
    const double w = ri * s.send[j];
    if (w == 0.0) continue;
    f(j, xi - s.x[j], yi - s.y[j], g, w);
  }
}

struct PairTensor {
  double xx, yy, xy, yx;  // yx = xy unless the kernel correction is on
};

// sigma_i/rho_i^2 + sigma_j/rho_j^2 - Pi_ij I [+ (R_i + R_j) f_ij^n]: the tensor of the momentum
// equation (eq. 6) and of the energy equation's pair work. With the kernel correction the
// stress terms are sigma_i L_i/rho_i^2 + sigma_j L_j/rho_j^2 (cache_stress): the momentum
// equation is then the adjoint of the corrected velocity gradient, so the work the forces do is
// the work the stress update stores (energy conserved), and momentum stays conserved.
template <typename K, bool Visc, bool Art, bool Corr>
inline PairTensor pair_tensor(const Solver::State& s, const KernelEval<K>& kern, Index i, Index j,
                              double dx, double dy, double r2, double vijx, double vijy) {
  const double txy = s.srxy[i] + s.srxy[j];
  PairTensor t{s.srxx[i] + s.srxx[j], s.sryy[i] + s.sryy[j], txy,
               Corr ? s.sryx[i] + s.sryx[j] : txy};
  if constexpr (Visc) {
    // Monaghan viscosity (eq. 8, typo fixed); it acts as a pressure: -Pi I.
    const double vdotx = vijx * dx + vijy * dy;
    if (vdotx < 0) {
      const double mu = s.h * vdotx / (r2 + 0.01 * s.h * s.h);
      const double pi_ij =
          (-s.alpha * s.cp * mu + s.beta * mu * mu) / (0.5 * (s.rho[i] + s.rho[j]));
      t.xx -= pi_ij;
      t.yy -= pi_ij;
    }
  }
  if constexpr (Art) {
    // Monaghan-Gray artificial stress, f_ij = W(r) / W(dx).
    const double fn = std::get<MonaghanGray>(s.models).pair_factor(kern.W(std::sqrt(r2)));
    t.xx += (s.rxx[i] + s.rxx[j]) * fn;
    t.yy += (s.ryy[i] + s.ryy[j]) * fn;
    t.xy += (s.rxy[i] + s.rxy[j]) * fn;
    t.yx += (s.rxy[i] + s.rxy[j]) * fn;
  }
  return t;
}

// The pair's work: -1/2 m_j w T : (v_ij (x) gradW), the energy equation of SPEC §1 (pressure
// part plus S : eps / rho) in the symmetric form that balances the momentum equation's work
// pair by pair.
inline double pair_work(const PairTensor& t, double mw, double vijx, double vijy, double gx,
                        double gy) {
  return -0.5 * mw * (t.xx * vijx * gx + t.xy * vijx * gy + t.yx * vijy * gx + t.yy * vijy * gy);
}

}  // namespace ikspes::detail
