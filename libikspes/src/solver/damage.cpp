// The damage model's fracture check (models/nonlocal_damage.hpp), a template over the failure
// criterion whose index drives it:
// 1. every particle of the rock computes the failure indices of its effective stress;
// 2. where some particle is past its onset, the particles within l of it average the indices
//    over l (a coarse grid of cells of side l: a particle's disc of radius l lies in the 3 x 3
//    cells around its own), and raise their damage to that of the averages; the stress is
//    degraded to the new damage at once;
// 3. a particle whose damage reaches kFailedDamage takes the failed state of the mode that
//    drove it (in index order, like check_fracture).
// Cost: step 1 is one pass over the particles; steps 2-3 run only where damage can grow.
// Determinism: each particle writes only its own entries, and its sums run over the grid in a
// fixed order (cells, then members by index).
#include <algorithm>
#include <cmath>

#include "models.hpp"

namespace ikspes::detail {

namespace {

// The rock the average runs over: not excavated (an opening), not a fissure (a joint, not rock).
bool in_rock(std::uint8_t st) {
  return st != static_cast<std::uint8_t>(ParticleState::Excavated) &&
         st != static_cast<std::uint8_t>(ParticleState::Fissure);
}
// Damage can grow: intact or failed rock.
bool damageable(std::uint8_t st) {
  return st == static_cast<std::uint8_t>(ParticleState::Intact) ||
         st == static_cast<std::uint8_t>(ParticleState::TensileFailed) ||
         st == static_cast<std::uint8_t>(ParticleState::ShearFailed);
}

// Step 1: the indices; returns whether any particle is past its onset.
template <typename Criterion>
bool compute_indices(Solver::State& s) {
  const Criterion& crit = std::get<Criterion>(s.models);
  const NonlocalDamage& dmg = std::get<NonlocalDamage>(s.models);
  const auto n = static_cast<std::ptrdiff_t>(s.p.size());
  int hot = 0;
#pragma omp parallel for schedule(static) num_threads(s.threads) reduction(max : hot)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (!in_rock(s.state[i])) {
      s.index_t[i] = s.index_s[i] = 0.0f;
      continue;
    }
    const PlaneStress e = dmg.effective({s.sxx[i], s.syy[i], s.szz[i], s.sxy[i]}, s.damage[i]);
    const FailureIndex f =
        failure_index(crit, in_plane_principal(e.xx, e.yy, e.xy), {s.ucs[i], s.sigt[i], s.coh[i]});
    s.index_t[i] = static_cast<float>(f.tensile);
    s.index_s[i] = static_cast<float>(f.shear);
    hot = std::max(hot, int(f.tensile > 1.0 || f.shear > dmg.onset));
  }
  return hot != 0;
}

// The grid of the rock's particles, and which cells hold a particle past its onset.
void build_grid(Solver::State& s) {
  auto& g = s.damage_grid;
  const NonlocalDamage& dmg = std::get<NonlocalDamage>(s.models);
  const std::size_t n = s.p.size();
  double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
  for (std::size_t i = 0; i < n; ++i) {
    if (!in_rock(s.state[i])) continue;
    xmin = std::min(xmin, s.x[i]), xmax = std::max(xmax, s.x[i]);
    ymin = std::min(ymin, s.y[i]), ymax = std::max(ymax, s.y[i]);
  }
  g.cell = dmg.length;
  g.x0 = xmin, g.y0 = ymin;
  g.nx = static_cast<int>((xmax - xmin) / g.cell) + 1;
  g.ny = static_cast<int>((ymax - ymin) / g.cell) + 1;
  const std::size_t cells = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  g.start.assign(cells + 1, 0);
  g.hot.assign(cells, 0);
  auto cell_of = [&](std::size_t i) {
    const int cx = std::clamp(static_cast<int>((s.x[i] - g.x0) / g.cell), 0, g.nx - 1);
    const int cy = std::clamp(static_cast<int>((s.y[i] - g.y0) / g.cell), 0, g.ny - 1);
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(g.nx) +
           static_cast<std::size_t>(cx);
  };
  for (std::size_t i = 0; i < n; ++i)
    if (in_rock(s.state[i])) g.start[cell_of(i) + 1] += 1;
  for (std::size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
  g.members.resize(g.start[cells]);
  std::vector<Index> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!in_rock(s.state[i])) continue;
    const std::size_t c = cell_of(i);
    g.members[fill[c]++] = static_cast<Index>(i);
    if (s.index_t[i] > 1.0f || s.index_s[i] > static_cast<float>(dmg.onset)) g.hot[c] = 1;
  }
}

// Steps 2-3.
void grow_damage(Solver::State& s) {
  const auto& g = s.damage_grid;
  const NonlocalDamage& dmg = std::get<NonlocalDamage>(s.models);
  const auto n = static_cast<std::ptrdiff_t>(s.active.size());
  // The energy dissipated, summed per block of kBlock particles (a block is one chunk of the
  // schedule, walked in order by one thread), then over the blocks in order: the same bits
  // for any thread count.
  constexpr std::ptrdiff_t kBlock = 256;
  s.dissipated.assign(static_cast<std::size_t>(n / kBlock + 1), 0.0);
  const double G = s.G, K = s.K;
  std::size_t failures = 0;
#pragma omp parallel for schedule(dynamic, kBlock) num_threads(s.threads) reduction(+ : failures)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = s.active[k];
    s.failed_now[i] = 0;
    if (!damageable(s.state[i])) continue;
    const int cx = std::clamp(static_cast<int>((s.x[i] - g.x0) / g.cell), 0, g.nx - 1);
    const int cy = std::clamp(static_cast<int>((s.y[i] - g.y0) / g.cell), 0, g.ny - 1);
    const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, g.nx - 1);
    const int y0 = std::max(cy - 1, 0), y1 = std::min(cy + 1, g.ny - 1);
    bool near_hot = false;
    for (int y = y0; y <= y1 && !near_hot; ++y)
      for (int x = x0; x <= x1; ++x) near_hot |= g.hot[std::size_t(y) * g.nx + x] != 0;
    if (!near_hot) continue;
    double sw = 0.0, st = 0.0, ss = 0.0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const std::size_t c = std::size_t(y) * g.nx + x;
        for (Index q = g.start[c]; q < g.start[c + 1]; ++q) {
          const Index j = g.members[q];
          const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
          const double w = dmg.weight(dx * dx + dy * dy) * s.vol[j];
          sw += w;
          st += w * s.index_t[j];
          ss += w * s.index_s[j];
        }
      }
    const ParticleStrength str{s.ucs[i], s.sigt[i], s.coh[i]};
    const double dt_ = dmg.tensile_curve(str).damage(st / sw);
    const double ds_ = dmg.shear_curve(str).damage(ss / sw);
    const double d_old = s.damage[i];
    const double d_new = std::max({d_old, dt_, ds_});
    if (d_new <= d_old) continue;
    const PlaneStress e = dmg.effective({s.sxx[i], s.syy[i], s.szz[i], s.sxy[i]}, d_old);
    const PlaneStress a = dmg.actual(e, d_new);
    // Y dD V: Y the effective elastic energy density of what damage degrades (the deviator and
    // a tensile pressure), the damage's energy release rate.
    const double pe = -(e.xx + e.yy + e.zz) / 3.0;
    const double q = von_mises(e.xx + pe, e.yy + pe, e.zz + pe, e.xy);
    const double Y = q * q / (6.0 * G) + (pe < 0.0 ? pe * pe / (2.0 * K) : 0.0);
    s.dissipated[static_cast<std::size_t>(k / kBlock)] += Y * (d_new - d_old) * s.vol[i];
    s.sxx[i] = a.xx, s.syy[i] = a.yy, s.szz[i] = a.zz, s.sxy[i] = a.xy;
    s.damage[i] = d_new;
    if (d_new >= kFailedDamage && s.state[i] == static_cast<std::uint8_t>(ParticleState::Intact)) {
      s.failed_now[i] =
          static_cast<std::uint8_t>(dt_ >= ds_ ? FailureMode::Tensile : FailureMode::Shear);
      failures += 1;
    }
  }
  for (const double e : s.dissipated) s.fracture_energy += e;
  if (failures == 0) return;
  for (const Index i : s.active)
    if (s.failed_now[i]) s.record_failure(i);
}

template <typename Criterion>
void check_damage(Solver::State& s) {
  if (!compute_indices<Criterion>(s)) return;
  build_grid(s);
  grow_damage(s);
}

}  // namespace

void select_damage(Solver::State& s) {
  with_failure_criterion(s.scene, [&]<typename Criterion>(std::type_identity<Criterion>) {
    s.check_fracture = &check_damage<Criterion>;
  });
}

}  // namespace ikspes::detail
