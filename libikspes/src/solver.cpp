// The IKSPH-2D solver. The step (Solver::step) reads like the method: one line per phase, in the
// order of SPEC §1-§2. The pair loops are templates instantiated once per combination of the
// features a scene can switch (kernel, viscosity, energy equation, kernel correction, artificial
// stress) and chosen when the solver is built, so a feature that is off costs nothing in them.
//
// Determinism: every loop is a per-particle gather over a neighbour list in ascending order,
// writing only its own particle; reductions are max/min or integer sums (order-free) or serial.
#include "ikspes/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "boundary_conditions.hpp"
#include "ikspes/checkpoint.hpp"
#include "ikspes/kernel.hpp"
#include "ikspes/neighbours.hpp"

namespace ikspes {

namespace {

using Index = std::uint32_t;

}  // namespace

struct Solver::State {
  Scene scene;
  Particles p;

  // Material and method constants.
  double K = 0, G = 0, rho0 = 0, cp = 0, h = 0, dx = 0, support2 = 0;
  double vref = 0, max_speed = 0;
  double alpha = 0, beta = 0;
  double art_eps = 0, art_n = 0, art_w_dx = 0;
  double viscous_omega = 0;

  // Views of the particle fields (stable: Particles is not resized while the solver runs).
  std::span<double> x, y, vx, vy, ux, uy, sxx, syy, szz, sxy, rho, m, xi, e;
  std::span<std::uint8_t> state, mode;
  std::span<std::int32_t> fstep, tunnel;
  std::span<const double> ucs, sigt, coh;

  // Per-particle scratch of the step.
  std::vector<double> ax, ay, drho, de, lxx, lxy, lyx, lyy;
  std::vector<double> bxx, bxy, byx, byy;  // kernel correction matrix (SPEC §1, Bonet-Lok)
  std::vector<double> srxx, sryy, srxy;    // sigma / rho^2, cached once per step
  std::vector<double> sryx;                // kernel correction: sigma L / rho^2 is not symmetric
  std::vector<double> rxx, ryy, rxy;       // Monaghan-Gray artificial stress
  std::vector<double> recv, send;          // the mark split by role: xi_ij = recv_i * send_j
  // Pair cache of one step, parallel to the neighbour list: the kernel gradient factor of each
  // pair the rates loop used (0: outside the support or a broken pair), reused by the forces.
  std::vector<double> gf;
  std::vector<double> vol;  // m / rho of each particle at the start of the step
  std::vector<std::uint8_t> held, failed_now;
  std::vector<std::uint8_t> isolated;    // no neighbour interacts any more: a loose fragment
  std::vector<std::uint8_t> prescribed;  // stress set by the excavation ramp, not by the rock
  std::vector<Index> active;             // particles that are integrated: not held, receive forces
  std::vector<Index> drifting;           // free fragments: failed, still moving
  NeighbourSearch nbr;
  double skin = 0;
  detail::BoundaryConditions bc;  // scene.boundaries: prescribed velocities, reactions

  long step = 0;
  double time = 0, dt = 0, fixed_dt = 0;
  std::size_t tensile = 0, shear = 0;
  DampingSpec damping{DampingKind::None, 0.0};
  bool fracture = false;  // this stage checks fracture

  // Gradual excavation (a ramp of the stress the tunnel particles carry).
  std::vector<Index> ramp;
  std::vector<double> ramp_sxx, ramp_syy, ramp_szz, ramp_sxy;
  double ramp_ps = 0;
  long ramp_steps = 0, ramp_done = 0;
  std::vector<char> opened;  // per tunnel index

  // Wall of the tunnels opened last, for the convergence.
  std::vector<Index> wall;
  std::vector<double> wall_nx, wall_ny, wall_x0, wall_y0;
  double wall_p0 = 0;

  // Where run() is (checkpoint.hpp): the stage, the steps done in it, a balance stage's quiet
  // steps, the stage's result so far and the finished stages; resumed: restored from a snapshot.
  std::size_t stage_index = 0;
  long stage_k = 0;
  bool in_stage = false, resumed = false;
  int quiet = 0;
  StageResult partial;
  std::vector<StageResult> done;

  StepProfile profile;

  // Total Lagrangian (solver.formulation): the initial positions (persistent: x - u is not
  // bit-exact after many steps), their neighbour list and corrected-gradient matrix L0, and the
  // Green strain of the last rates pass (for the strain energy).
  bool tl = false;
  double lame = 0;  // lambda = K - 2G/3
  std::vector<double> x0, y0, l0xx, l0xy, l0yx, l0yy, gxx, gyy, gxy;
  NeighbourSearch nbr0;
  // Per pair of nbr0's list (which holds exactly the pairs inside the support): m_j g_ij and
  // V0_j L0_i g_ij. Functions of the initial configuration only, so computed once (and again
  // after a restore, from the stored x0, y0), exactly the numbers the loops would compute.
  std::vector<double> tl_mgx, tl_mgy, tl_vcx, tl_vcy;
  void tl_reference();

  void (*rates)(State&) = nullptr;
  void (*forces)(State&) = nullptr;

  double pressure_eos(double density, double energy) const;
  double density_for_pressure(double pressure, double energy) const;
  void refresh_lists();
  void update_neighbours();
  void cache_stress_terms();
  void update_stress();
  void check_fracture();
  void kick(double half_dt);
  void drift();
  void apply_ramp();
  void open_fissures(double mark);
  void recompute_accelerations();
  void check_blowup() const;
  double next_dt() const;
  double max_speed_now() const;
};

namespace {

// ---- Pair loops (templates over the features) -------------------------------------------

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
// stress terms are sigma_i L_i/rho_i^2 + sigma_j L_j/rho_j^2 (cache_stress_terms): the momentum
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
    const double q = kern.W(std::sqrt(r2)) / s.art_w_dx;
    const double fn = s.art_n == 4.0 ? (q * q) * (q * q) : std::pow(q, s.art_n);  // n = 4 default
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

// Velocity gradient, density rate (eq. 5) and, with the energy equation, its pair part.
template <typename K, bool Visc, bool Energy, bool Corr, bool Art>
void rates_loop(Solver::State& s) {
  const KernelEval<K> kern(s.h);
  s.gf.resize(s.nbr.list().pairs());  // the pair cache of this step (forces_loop)
  const auto np = static_cast<std::ptrdiff_t>(s.p.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < np; ++i) s.vol[i] = s.m[i] / s.rho[i];  // V_j, once a step
  const auto n = static_cast<std::ptrdiff_t>(s.active.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = s.active[k];
    double bxx = 1, bxy = 0, byx = 0, byy = 1;
    if constexpr (Corr) {
      // L_i = [sum_j V_j gradW_ij (x) (x_j - x_i)]^-1 (Randles-Libersky / Bonet-Lok).
      double mxx = 0, mxy = 0, myx = 0, myy = 0;
      for_each_pair(s, kern, i,
                    [&](std::uint32_t pk, Index j, double dx, double dy, double r2, double w) {
                      const double g = kern.grad_factor(std::sqrt(r2));
                      s.gf[pk] = g;
                      const double f = g * w * s.vol[j];
                      mxx -= f * dx * dx;
                      mxy -= f * dx * dy;
                      myx -= f * dy * dx;
                      myy -= f * dy * dy;
                    });
      const double det = mxx * myy - mxy * myx;
      if (std::abs(det) > 1e-3) {  // too few neighbours: keep the plain gradient
        bxx = myy / det;
        bxy = -mxy / det;
        byx = -myx / det;
        byy = mxx / det;
      }
      s.bxx[i] = bxx, s.bxy[i] = bxy, s.byx[i] = byx, s.byy[i] = byy;
    }
    const double vxi = s.vx[i], vyi = s.vy[i];
    double lxx = 0, lxy = 0, lyx = 0, lyy = 0, drho = 0, de = 0;
    int links = 0;
    auto pair = [&](Index j, double dx, double dy, double r2, double w, double f) {
      ++links;
      double gx = f * dx, gy = f * dy;
      if constexpr (Corr) {
        const double cx = bxx * gx + bxy * gy;
        gy = byx * gx + byy * gy;
        gx = cx;
      }
      const double vijx = vxi - s.vx[j], vijy = vyi - s.vy[j];
      const double mw = s.m[j] * w;
      drho += mw * (vijx * gx + vijy * gy);  // eq. 5
      const double vol = w * s.vol[j];       // (grad v)_i = -sum_j V_j v_ij (x) grad W_ij
      lxx -= vol * vijx * gx;
      lxy -= vol * vijx * gy;
      lyx -= vol * vijy * gx;
      lyy -= vol * vijy * gy;
      // The pair work with the plain gradient, as in forces_loop (the correction is in the tensor).
      if constexpr (Energy)
        de += pair_work(pair_tensor<K, Visc, Art, Corr>(s, kern, i, j, dx, dy, r2, vijx, vijy), mw,
                        vijx, vijy, f * dx, f * dy);
    };
    if constexpr (Corr) {  // the factors are cached already
      for_each_cached_pair(s, i, [&](Index j, double dx, double dy, double f, double w) {
        pair(j, dx, dy, dx * dx + dy * dy, w, f);
      });
    } else {
      for_each_pair(s, kern, i,
                    [&](std::uint32_t pk, Index j, double dx, double dy, double r2, double w) {
                      const double f = kern.grad_factor(std::sqrt(r2));
                      s.gf[pk] = f;
                      pair(j, dx, dy, r2, w, f);
                    });
    }
    s.lxx[i] = lxx, s.lxy[i] = lxy, s.lyx[i] = lyx, s.lyy[i] = lyy;
    s.drho[i] = drho;
    if constexpr (Energy) s.de[i] = de;
    s.isolated[i] = links == 0;
  }
}

// Momentum (eq. 6): dv_i/dt = sum_j m_j xi_ij (sigma_i/rho_i^2 + sigma_j/rho_j^2 - Pi_ij I
// [+ (R_i + R_j) f_ij^n]) . grad_i W_ij.
template <typename K, bool Visc, bool Art, bool Energy, bool Corr>
void forces_loop(Solver::State& s) {
  const KernelEval<K> kern(s.h);
  const auto n = static_cast<std::ptrdiff_t>(s.active.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = s.active[k];
    const double vxi = s.vx[i], vyi = s.vy[i];
    double ax = 0, ay = 0, de = 0;
    for_each_cached_pair(s, i, [&](Index j, double dx, double dy, double f, double w) {
      const double r2 = dx * dx + dy * dy;
      const double gx = f * dx, gy = f * dy;
      const double vijx = vxi - s.vx[j], vijy = vyi - s.vy[j];
      const PairTensor t = pair_tensor<K, Visc, Art, Corr>(s, kern, i, j, dx, dy, r2, vijx, vijy);
      const double mw = s.m[j] * w;
      ax += mw * (t.xx * gx + t.xy * gy);
      ay += mw * (t.yx * gx + t.yy * gy);
      // The same pair work as in rates_loop, with the updated stress: the internal energy is
      // advanced with the mean of the two (second order, like the leapfrog).
      if constexpr (Energy) de += pair_work(t, mw, vijx, vijy, gx, gy);
    });
    s.ax[i] = ax;
    s.ay[i] = ay;
    if constexpr (Energy) s.e[i] += 0.5 * s.dt * (de - s.de[i]);
  }
}

// ---- Total Lagrangian (solver.formulation "total_lagrangian"; ours, elastic specimens) ------
// Everything in the initial configuration X (x0, y0): the neighbours, the kernel gradient
// g_ij = grad_X W(X_ij) and its Bonet-Lok correction L0_i. Deformation gradient
// F_i = I - sum_j V0_j u_ij (x) L0_i g_ij, Green strain E = (F^T F - I)/2, Saint Venant-Kirchhoff
// S = lambda tr(E) I + 2G E (plane strain), first Piola-Kirchhoff P = F S, and the momentum
// equation a_i = sum_j m_j (P_i L0_i + P_j L0_j) g_ij / rho0^2, the adjoint of F's rate: the forces
// derive from the strain energy sum_i V0_i W(E_i), so the leapfrog keeps the energy. No tensile
// instability: the neighbours and the kernel never change (as SPHinXsys's solid dynamics).

// Calls f(j, dX, dY, r2, w) for each initial neighbour j of i inside the support.
template <typename K, typename F>
inline void for_each_initial_pair(const Solver::State& s, const KernelEval<K>& kern, Index i,
                                  F&& f) {
  const double xi = s.x0[i], yi = s.y0[i], ri = s.recv[i];
  for (const Index j : s.nbr0.list().of(i)) {
    const double dx = xi - s.x0[j], dy = yi - s.y0[j];
    const double r2 = dx * dx + dy * dy;
    if (r2 >= kern.support2) continue;
    const double w = ri * s.send[j];
    if (w == 0.0) continue;
    f(j, dx, dy, r2, w);
  }
}

// Calls f(j, k, w) for each initial neighbour j of i (k: the pair's place in nbr0's list, the
// index into the tl_ pair cache) whose mark w is not 0.
template <typename F>
inline void for_each_cached_initial_pair(const Solver::State& s, Index i, F&& f) {
  const double ri = s.recv[i];
  const auto& list = s.nbr0.list();
  for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
    const Index j = list.indices[k];
    const double w = ri * s.send[j];
    if (w != 0.0) f(j, k, w);
  }
}

// F, E, the Cauchy stress (for the output, the history and the blow-up check), rho = rho0 / J,
// and P L0 / rho0^2 in the stress cache (srxx, srxy, sryx, sryy).
template <typename K>
void tl_rates(Solver::State& s) {
  const auto n = static_cast<std::ptrdiff_t>(s.active.size());
  const double inv = 1.0 / (s.rho0 * s.rho0), g2 = 2.0 * s.G;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = s.active[k];
    const double bxx = s.l0xx[i], bxy = s.l0xy[i], byx = s.l0yx[i], byy = s.l0yy[i];
    const double uxi = s.ux[i], uyi = s.uy[i];
    double hxx = 0, hxy = 0, hyx = 0, hyy = 0;
    int links = 0;
    for_each_cached_initial_pair(s, i, [&](Index j, std::uint32_t pk, double w) {
      ++links;
      const double cx = w * s.tl_vcx[pk], cy = w * s.tl_vcy[pk];  // V0_j L0_i g_ij
      const double uijx = uxi - s.ux[j], uijy = uyi - s.uy[j];
      hxx -= uijx * cx;
      hxy -= uijx * cy;
      hyx -= uijy * cx;
      hyy -= uijy * cy;
    });
    const double fxx = 1 + hxx, fxy = hxy, fyx = hyx, fyy = 1 + hyy;
    const double exx = 0.5 * (fxx * fxx + fyx * fyx - 1.0),
                 eyy = 0.5 * (fxy * fxy + fyy * fyy - 1.0);
    const double exy = 0.5 * (fxx * fxy + fyx * fyy);
    const double tr = exx + eyy;
    const double Sxx = s.lame * tr + g2 * exx, Syy = s.lame * tr + g2 * eyy, Sxy = g2 * exy;
    const double Szz = s.lame * tr;
    const double pxx = fxx * Sxx + fxy * Sxy, pxy = fxx * Sxy + fxy * Syy;
    const double pyx = fyx * Sxx + fyy * Sxy, pyy = fyx * Sxy + fyy * Syy;
    const double J = fxx * fyy - fxy * fyx;
    s.sxx[i] = (pxx * fxx + pxy * fxy) / J;
    s.syy[i] = (pyx * fyx + pyy * fyy) / J;
    s.sxy[i] = (pxx * fyx + pxy * fyy) / J;
    s.szz[i] = Szz / J;
    s.rho[i] = s.rho0 / J;
    s.srxx[i] = (pxx * bxx + pxy * byx) * inv;
    s.srxy[i] = (pxx * bxy + pxy * byy) * inv;
    s.sryx[i] = (pyx * bxx + pyy * byx) * inv;
    s.sryy[i] = (pyx * bxy + pyy * byy) * inv;
    s.gxx[i] = exx, s.gyy[i] = eyy, s.gxy[i] = exy;
    s.isolated[i] = links == 0;
  }
}

template <typename K>
void tl_forces(Solver::State& s) {
  const auto n = static_cast<std::ptrdiff_t>(s.active.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = s.active[k];
    double ax = 0, ay = 0;
    for_each_cached_initial_pair(s, i, [&](Index j, std::uint32_t pk, double w) {
      const double gx = w * s.tl_mgx[pk], gy = w * s.tl_mgy[pk];  // m_j g_ij
      ax += (s.srxx[i] + s.srxx[j]) * gx + (s.srxy[i] + s.srxy[j]) * gy;
      ay += (s.sryx[i] + s.sryx[j]) * gx + (s.sryy[i] + s.sryy[j]) * gy;
    });
    s.ax[i] = ax;
    s.ay[i] = ay;
  }
}

// L0 from the initial configuration (once; and after a restore).
template <typename K>
void tl_correction(Solver::State& s) {
  const KernelEval<K> kern(s.h);
  const auto n = static_cast<std::ptrdiff_t>(s.p.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double mxx = 0, mxy = 0, myx = 0, myy = 0;
    for_each_initial_pair(s, kern, static_cast<Index>(i),
                          [&](Index j, double dx, double dy, double r2, double w) {
                            const double f = kern.grad_factor(std::sqrt(r2)) * w * s.m[j] / s.rho0;
                            mxx -= f * dx * dx;
                            mxy -= f * dx * dy;
                            myx -= f * dy * dx;
                            myy -= f * dy * dy;
                          });
    const double det = mxx * myy - mxy * myx;
    double bxx = 1, bxy = 0, byx = 0, byy = 1;
    if (std::abs(det) > 1e-3) bxx = myy / det, bxy = -mxy / det, byx = -myx / det, byy = mxx / det;
    s.l0xx[i] = bxx, s.l0xy[i] = bxy, s.l0yx[i] = byx, s.l0yy[i] = byy;
  }
}

// The one place scene features become template arguments.
template <typename K, bool Visc, bool Energy, bool Corr, bool Art>
void set_loops(Solver::State& s) {
  s.rates = &rates_loop<K, Visc, Energy, Corr, Art>;
  s.forces = &forces_loop<K, Visc, Art, Energy, Corr>;
}

// Turns the runtime flags into template arguments, one at a time.
template <typename K, bool... Fixed, typename... Rest>
void dispatch(Solver::State& s, bool flag, Rest... rest) {
  if constexpr (sizeof...(Rest) == 0) {
    flag ? set_loops<K, Fixed..., true>(s) : set_loops<K, Fixed..., false>(s);
  } else {
    flag ? dispatch<K, Fixed..., true>(s, rest...) : dispatch<K, Fixed..., false>(s, rest...);
  }
}

// The one place scene features become template arguments.
template <typename K>
void choose_loops(Solver::State& s, bool visc, bool energy, bool corr, bool art) {
  dispatch<K>(s, visc, energy, corr, art);
}

}  // namespace

// ---- Equation of state (SPEC §1) -----------------------------------------------------------

double Solver::State::pressure_eos(double density, double energy) const {
  const double eta = density / rho0 - 1.0;
  if (scene.solver.eos == EquationOfState::Linear) return K * eta;
  // Mie-Gruneisen (article eq. 2).
  const auto& v = scene.solver;
  const double a0 = rho0 * v.bulk_sound_speed * v.bulk_sound_speed;
  const double sm1 = v.hugoniot_slope - 1.0;
  const double b0 = a0 * (1.0 + 2.0 * sm1), c0 = a0 * (2.0 * sm1 + 3.0 * sm1 * sm1);
  const double ph = eta > 0 ? a0 * eta + b0 * eta * eta + c0 * eta * eta * eta : a0 * eta;
  return (1.0 - 0.5 * v.gruneisen_gamma * eta) * ph + v.gruneisen_gamma * density * energy;
}

double Solver::State::density_for_pressure(double pressure, double energy) const {
  if (scene.solver.eos == EquationOfState::Linear) return rho0 * (1.0 + pressure / K);
  // Newton on p(rho, e) = pressure; p is smooth and monotone near rho0.
  double rhoi = rho0 * (1.0 + pressure / K);
  for (int it = 0; it < 50; ++it) {
    const double f = pressure_eos(rhoi, energy) - pressure;
    const double d =
        (pressure_eos(rhoi * (1 + 1e-7), energy) - pressure_eos(rhoi, energy)) / (rhoi * 1e-7);
    const double next = rhoi - f / d;
    if (std::abs(next - rhoi) < 1e-14 * rho0) return next;
    rhoi = next;
  }
  return rhoi;
}

FailureCriterion::FailureCriterion(double friction_angle_deg) {
  const double phi = friction_angle_deg * std::numbers::pi / 180.0;
  n_phi = (1.0 + std::sin(phi)) / (1.0 - std::sin(phi));
  c_factor = 2.0 * std::cos(phi) / (1.0 - std::sin(phi));
}

// ---- Construction ---------------------------------------------------------------------------

Solver::Solver(const Scene& scene, Particles particles) : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.scene = scene;
  s.p = std::move(particles);
  const auto& mat = scene.material;
  const auto& sol = scene.solver;
  if (sol.threads > 0) omp_set_num_threads(sol.threads);
  s.K = mat.bulk_modulus();
  s.G = mat.shear_modulus();
  s.rho0 = mat.density;
  s.cp = std::sqrt((s.K + 4.0 * s.G / 3.0) / s.rho0);
  s.dx = scene.discretisation.spacing;
  s.h = scene.discretisation.smoothing_length();
  s.support2 = std::pow(scene.discretisation.support_radius(), 2);
  s.max_speed = sol.max_speed;
  s.alpha = sol.viscosity_alpha;
  s.beta = sol.viscosity_beta;
  s.art_eps = sol.artificial_stress_epsilon;
  s.art_n = sol.artificial_stress_exponent;
  s.skin = sol.neighbour_skin * s.dx;
  s.viscous_omega = std::numbers::pi * s.cp / std::max(scene.domain.size.x, scene.domain.size.y);
  {
    const auto& st = scene.in_situ;
    const double c = 0.5 * (st.sxx + st.syy), r = std::hypot(0.5 * (st.sxx - st.syy), st.sxy);
    const double mag = std::max({std::abs(c + r), std::abs(c - r), 1e-6 * mat.youngs_modulus});
    s.vref = mag / (s.rho0 * s.cp);
  }

  Particles& p = s.p;
  s.x = p.real(Field::Position, 0), s.y = p.real(Field::Position, 1);
  s.vx = p.real(Field::Velocity, 0), s.vy = p.real(Field::Velocity, 1);
  s.ux = p.real(Field::Displacement, 0), s.uy = p.real(Field::Displacement, 1);
  s.sxx = p.real(Field::Stress, kXX), s.syy = p.real(Field::Stress, kYY);
  s.szz = p.real(Field::Stress, kZZ), s.sxy = p.real(Field::Stress, kXY);
  s.rho = p.real(Field::Density), s.m = p.real(Field::Mass), s.xi = p.real(Field::Mark);
  s.e = p.real(Field::InternalEnergy);
  s.state = p.uint8(Field::State), s.mode = p.uint8(Field::FailureMode);
  s.fstep = p.int32(Field::FailureStep), s.tunnel = p.int32(Field::Tunnel);
  s.ucs = p.real(Field::Ucs), s.sigt = p.real(Field::TensileStrength);
  s.coh = p.real(Field::Cohesion);

  const std::size_t n = p.size();
  for (auto* v : {&s.ax, &s.ay, &s.drho, &s.de, &s.lxx, &s.lxy, &s.lyx, &s.lyy, &s.srxx, &s.sryy,
                  &s.srxy, &s.recv, &s.send})
    v->assign(n, 0.0);
  if (sol.kernel_correction) {
    // The identity until a rates pass computes it (held particles keep it: they send sigma).
    for (auto* v : {&s.bxx, &s.byy}) v->assign(n, 1.0);
    for (auto* v : {&s.bxy, &s.byx, &s.sryx}) v->assign(n, 0.0);
  }
  if (sol.artificial_stress)
    for (auto* v : {&s.rxx, &s.ryy, &s.rxy}) v->assign(n, 0.0);
  s.held.assign(n, 0);
  s.failed_now.assign(n, 0);
  s.isolated.assign(n, 0);
  s.vol.assign(n, 0.0);
  s.prescribed.assign(n, 0);
  s.opened.assign(scene.tunnels.size(), 0);

  // Boundary regions: their particles are integrated (stress and forces) with the velocity
  // prescribed; only far-field boundary particles are held.
  s.bc = detail::BoundaryConditions(scene, s.x, s.y, s.state);
  s.bc.apply(0.0, s.vx, s.vy);
  // The rock starts at its stress: density from the equation of state (SPEC §5).
  for (std::size_t i = 0; i < n; ++i) {
    const double pr = -(s.sxx[i] + s.syy[i] + s.szz[i]) / 3.0;
    if (sol.eos == EquationOfState::Linear) s.e[i] = 0.0;
    s.rho[i] = s.density_for_pressure(pr, s.e[i]);
    s.held[i] =
        s.state[i] == static_cast<std::uint8_t>(ParticleState::Boundary) && !s.bc.constrained(i);
  }
  const bool visc = s.alpha > 0 || s.beta > 0;
  const bool energy = sol.eos == EquationOfState::MieGruneisen;
  if (scene.discretisation.kernel == KernelKind::CubicSpline) {
    choose_loops<CubicSpline>(s, visc, energy, sol.kernel_correction, sol.artificial_stress);
    s.art_w_dx = KernelEval<CubicSpline>(s.h).W(s.dx);
  } else {
    choose_loops<WendlandC2>(s, visc, energy, sol.kernel_correction, sol.artificial_stress);
    s.art_w_dx = KernelEval<WendlandC2>(s.h).W(s.dx);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (s.state[i] == static_cast<std::uint8_t>(ParticleState::TensileFailed)) ++s.tensile;
    if (s.state[i] == static_cast<std::uint8_t>(ParticleState::ShearFailed)) ++s.shear;
  }
  // Frictional fissures are closed joints: they take part in the motion (mark 1) and never fail
  // as rock (their state stays "fissure"); update_stress limits their stress. Open ones keep the
  // mark 0 they were seeded with.
  if (scene.fissures.behaviour == FissureBehaviour::Frictional)
    for (std::size_t i = 0; i < n; ++i)
      if (s.state[i] == static_cast<std::uint8_t>(ParticleState::Fissure)) s.xi[i] = 1.0;
  s.fracture = sol.fracture;  // for step() outside of stages; each stage sets its own
  s.refresh_lists();
  s.nbr.build(s.x, s.y, std::sqrt(s.support2), s.skin);
  if (sol.formulation == Formulation::TotalLagrangian) {
    s.tl = true;
    s.lame = s.K - 2.0 * s.G / 3.0;
    for (auto* v : {&s.l0xx, &s.l0xy, &s.l0yx, &s.l0yy, &s.gxx, &s.gyy, &s.gxy, &s.sryx})
      v->assign(n, 0.0);
    s.x0.resize(n), s.y0.resize(n);
    for (std::size_t i = 0; i < n; ++i) s.x0[i] = s.x[i] - s.ux[i], s.y0[i] = s.y[i] - s.uy[i];
    if (scene.discretisation.kernel == KernelKind::CubicSpline)
      s.rates = &tl_rates<CubicSpline>, s.forces = &tl_forces<CubicSpline>;
    else
      s.rates = &tl_rates<WendlandC2>, s.forces = &tl_forces<WendlandC2>;
    s.tl_reference();
  }
  // Accelerations of the initial state, for the first half kick (total Lagrangian: from the
  // stress of the initial displacement, 0 for a fresh seed).
  s.recompute_accelerations();
  s.dt = s.next_dt();
}

Solver::~Solver() = default;

// The pair cache of the initial configuration (tl_mgx, tl_mgy, tl_vcx, tl_vcy), after L0.
template <typename K>
void tl_pair_cache(Solver::State& s) {
  const KernelEval<K> kern(s.h);
  const auto& list = s.nbr0.list();
  for (auto* v : {&s.tl_mgx, &s.tl_mgy, &s.tl_vcx, &s.tl_vcy}) v->assign(list.pairs(), 0.0);
  const auto n = static_cast<std::ptrdiff_t>(s.p.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<Index>(ii);
    const double bxx = s.l0xx[i], bxy = s.l0xy[i], byx = s.l0yx[i], byy = s.l0yy[i];
    for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
      const Index j = list.indices[k];
      const double dx = s.x0[i] - s.x0[j], dy = s.y0[i] - s.y0[j];
      const double f = kern.grad_factor(std::sqrt(dx * dx + dy * dy));
      const double gx = f * dx, gy = f * dy;
      const double v0 = s.m[j] / s.rho0;
      s.tl_mgx[k] = s.m[j] * gx, s.tl_mgy[k] = s.m[j] * gy;
      s.tl_vcx[k] = v0 * (bxx * gx + bxy * gy), s.tl_vcy[k] = v0 * (byx * gx + byy * gy);
    }
  }
}

void Solver::State::tl_reference() {
  nbr0.build(x0, y0, std::sqrt(support2), 0.0);  // skin 0: exactly the pairs in the support
  if (scene.discretisation.kernel == KernelKind::CubicSpline) {
    tl_correction<CubicSpline>(*this);
    tl_pair_cache<CubicSpline>(*this);
  } else {
    tl_correction<WendlandC2>(*this);
    tl_pair_cache<WendlandC2>(*this);
  }
}

// The mark split by role, and the lists of particles each loop visits. Called when states
// change (fracture, excavation), not every step.
void Solver::State::refresh_lists() {
  const std::size_t n = p.size();
  const bool one_sided = scene.solver.mark == MarkMode::OneSided;
  active.clear();
  drifting.clear();
  for (std::size_t i = 0; i < n; ++i) {
    recv[i] = xi[i];
    send[i] = one_sided ? 1.0 : xi[i];  // SPEC §2: pair mark xi_i xi_j, or literal xi_i
    if (!held[i] && xi[i] != 0.0) active.push_back(static_cast<Index>(i));
    const auto st = static_cast<ParticleState>(state[i]);
    if (scene.solver.free_fragments && xi[i] == 0.0 &&
        (st == ParticleState::TensileFailed || st == ParticleState::ShearFailed))
      drifting.push_back(static_cast<Index>(i));
  }
}

// ---- Phases of a step -----------------------------------------------------------------------

void Solver::step() {
  State& s = *s_;
  using clock = std::chrono::steady_clock;
  auto t = clock::now();
  auto lap = [&t](double& acc) {  // adds the time since the last lap to a phase
    const auto now = clock::now();
    acc += std::chrono::duration<double>(now - t).count();
    t = now;
  };
  StepProfile& prof = s.profile;
  s.kick(0.5 * s.dt);  // v(n+1/2) = v(n) + dt/2 a(n)         (kick-drift-kick leapfrog)
  s.bc.apply(s.time + 0.5 * s.dt, s.vx, s.vy);  // boundary regions: prescribed velocities
  s.drift();                                    // x(n+1) = x(n) + dt v(n+1/2)
  lap(prof.integrate);
  s.update_neighbours();  // cell-linked Verlet lists, rebuilt when particles moved skin/2
  lap(prof.neighbours);
  s.apply_ramp();  // gradual excavation: the stress the tunnel particles carry
  lap(prof.stress);
  s.rates(s);  // velocity gradient, density rate (eq. 5), energy rate
  lap(prof.rates);
  s.update_stress();  // continuity, Jaumann deviatoric update (eq. 3-4), EOS (eq. 2)
  lap(prof.stress);
  if (s.fracture) s.check_fracture();  // tension cut-off, then Mohr-Coulomb
  lap(prof.fracture);
  s.cache_stress_terms();  // sigma / rho^2 and the artificial stress, once per particle
  s.forces(s);             // momentum (eq. 6) with viscosity (eq. 8)
  lap(prof.forces);
  s.kick(0.5 * s.dt);  // v(n+1) = v(n+1/2) + dt/2 a(n+1)
  s.bc.apply(s.time + s.dt, s.vx, s.vy);
  s.check_blowup();
  s.step += 1;
  s.time += s.dt;
  s.dt = s.next_dt();  // CFL with the P-wave speed
  lap(prof.integrate);
  prof.steps += 1;
}

void Solver::State::kick(double half_dt) {
  const auto n = static_cast<std::ptrdiff_t>(active.size());
  const DampingKind kind = damping.kind;
  const double a = damping.coefficient;
  const double c = 2.0 * damping.coefficient * viscous_omega;
  const bool freeze = !scene.solver.free_fragments;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = active[k];
    double fx = ax[i], fy = ay[i];
    if (kind == DampingKind::Local) {  // Cundall: F - alpha |F| sign(v), per component
      fx -= a * std::abs(fx) * ((vx[i] > 0) - (vx[i] < 0));
      fy -= a * std::abs(fy) * ((vy[i] > 0) - (vy[i] < 0));
    } else if (kind == DampingKind::Viscous) {
      fx -= c * vx[i];
      fy -= c * vy[i];
    }
    vx[i] += half_dt * fx;
    vy[i] += half_dt * fy;
    if (freeze && isolated[i]) vx[i] = vy[i] = 0.0;  // a fragment cut loose stays in place
  }
}

void Solver::State::drift() {
  for (const auto* list : {&active, &drifting}) {
    const auto n = static_cast<std::ptrdiff_t>(list->size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k) {
      const Index i = (*list)[k];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      ux[i] += dt * vx[i];
      uy[i] += dt * vy[i];
    }
  }
}

void Solver::State::update_neighbours() {
  if (nbr.needs_rebuild(x, y)) nbr.build(x, y, std::sqrt(support2), skin);
}

void Solver::State::update_stress() {
  if (tl) return;  // total Lagrangian: the stress follows from F (tl_rates)
  const auto n = static_cast<std::ptrdiff_t>(active.size());
  const bool energy = scene.solver.eos == EquationOfState::MieGruneisen;
  const double g2 = 2.0 * G;
  const bool frictional = scene.fissures.behaviour == FissureBehaviour::Frictional;
  const double sin_phi = std::sin(scene.fissures.friction_angle_deg * std::numbers::pi / 180.0);
  const bool residual = scene.solver.residual_frictional;
  const double sin_phi_r =
      std::sin(scene.solver.residual_friction_angle_deg * std::numbers::pi / 180.0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = active[k];
    if (prescribed[i]) continue;  // a tunnel particle of a gradual excavation (apply_ramp)
    rho[i] += dt * drho[i];       // continuity (eq. 5)
    const double p_old = -(sxx[i] + syy[i] + szz[i]) / 3.0;
    double Sxx = sxx[i] + p_old, Syy = syy[i] + p_old, Szz = szz[i] + p_old, Sxy = sxy[i];
    const double exx = lxx[i], eyy = lyy[i], exy = 0.5 * (lxy[i] + lyx[i]);
    const double w = 0.5 * (lxy[i] - lyx[i]);  // spin Omega_xy
    const double tr3 = (exx + eyy) / 3.0;      // plane strain: eps_zz rate = 0
    if (energy) e[i] += dt * de[i];
    // Jaumann rate (eq. 3-4): dS/dt = 2G (eps - tr/3 I) + S Omega^T + Omega S.
    const double dSxx = g2 * (exx - tr3) + 2.0 * w * Sxy;
    const double dSyy = g2 * (eyy - tr3) - 2.0 * w * Sxy;
    const double dSzz = g2 * (-tr3);
    const double dSxy = g2 * exy + w * (Syy - Sxx);
    Sxx += dt * dSxx, Syy += dt * dSyy, Szz += dt * dSzz, Sxy += dt * dSxy;
    const double pnew = pressure_eos(rho[i], energy ? e[i] : 0.0);
    sxx[i] = Sxx - pnew, syy[i] = Syy - pnew, szz[i] = Szz - pnew, sxy[i] = Sxy;
    const auto st = static_cast<ParticleState>(state[i]);
    const bool joint = frictional && st == ParticleState::Fissure;
    const bool broken =
        residual && (st == ParticleState::TensileFailed || st == ParticleState::ShearFailed);
    if (joint || broken) {
      // A closed joint, or broken rock with a residual strength: friction without cohesion, no
      // tension (frictional_fissure_stress).
      const FissureStress f =
          frictional_fissure_stress(sxx[i], syy[i], sxy[i], joint ? sin_phi : sin_phi_r);
      sxx[i] = f.xx, syy[i] = f.yy, sxy[i] = f.xy;
      if (f.open) {
        szz[i] = 0.0;
        rho[i] = density_for_pressure(0.0, energy ? e[i] : 0.0);
      }
    }
  }
}

// SPEC §2: tension first (largest tension-positive principal stress >= sigma_t), else
// Mohr-Coulomb s1 >= sigma_c + N_phi s3 (compression positive), with each particle's strengths.
void Solver::State::check_fracture() {
  const auto n = static_cast<std::ptrdiff_t>(active.size());
  const FailureCriterion crit(scene.material.friction_angle_deg);
  std::size_t failures = 0;
#pragma omp parallel for schedule(static) reduction(+ : failures)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = active[k];
    failed_now[i] = 0;
    if (state[i] != static_cast<std::uint8_t>(ParticleState::Intact)) continue;
    failed_now[i] = static_cast<std::uint8_t>(crit.test(sxx[i], syy[i], sxy[i], sigt[i], coh[i]));
    failures += failed_now[i] != 0;
  }
  if (failures == 0) return;
  for (const Index i : active) {
    if (!failed_now[i]) continue;
    const bool in_tension = failed_now[i] == 1;
    state[i] = static_cast<std::uint8_t>(in_tension ? ParticleState::TensileFailed
                                                    : ParticleState::ShearFailed);
    mode[i] = static_cast<std::uint8_t>(in_tension ? FailureMode::Tensile : FailureMode::Shear);
    fstep[i] = static_cast<std::int32_t>(step + 1);
    (in_tension ? tensile : shear) += 1;
    failed_now[i] = 0;
    if (scene.solver.residual_frictional) continue;  // stays in the rock, mark 1 (update_stress)
    xi[i] = 0.0;
    if (!scene.solver.free_fragments) vx[i] = vy[i] = 0.0;  // frozen in place
  }
  refresh_lists();
}

void Solver::State::cache_stress_terms() {
  if (tl) return;  // total Lagrangian: tl_rates fills the cache with P L0 / rho0^2
  const auto n = static_cast<std::ptrdiff_t>(p.size());
  const bool art = scene.solver.artificial_stress;
  const bool corr = scene.solver.kernel_correction;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double inv = 1.0 / (rho[i] * rho[i]);
    if (corr) {  // sigma L / rho^2, the adjoint of the corrected velocity gradient (pair_tensor)
      srxx[i] = (sxx[i] * bxx[i] + sxy[i] * byx[i]) * inv;
      srxy[i] = (sxx[i] * bxy[i] + sxy[i] * byy[i]) * inv;
      sryx[i] = (sxy[i] * bxx[i] + syy[i] * byx[i]) * inv;
      sryy[i] = (sxy[i] * bxy[i] + syy[i] * byy[i]) * inv;
    } else {
      srxx[i] = sxx[i] * inv, sryy[i] = syy[i] * inv, srxy[i] = sxy[i] * inv;
    }
    if (art) {
      // Monaghan-Gray: R = -eps sigma'/rho^2 on the tensile principal components, rotated back.
      const ArtificialStress a = monaghan_gray_stress(sxx[i], syy[i], sxy[i], inv, art_eps);
      rxx[i] = a.xx, ryy[i] = a.yy, rxy[i] = a.xy;
    }
  }
}

void Solver::State::apply_ramp() {
  if (ramp.empty() || ramp_done >= ramp_steps) return;
  ramp_done += 1;
  const double lam = 1.0 - double(ramp_done) / double(ramp_steps);  // 1 -> 0 over the stage
  for (std::size_t k = 0; k < ramp.size(); ++k) {
    const Index i = ramp[k];
    sxx[i] = lam * ramp_sxx[k] - (1 - lam) * ramp_ps;
    syy[i] = lam * ramp_syy[k] - (1 - lam) * ramp_ps;
    szz[i] = lam * ramp_szz[k] - (1 - lam) * ramp_ps;
    sxy[i] = lam * ramp_sxy[k];
    rho[i] = density_for_pressure(-(sxx[i] + syy[i] + szz[i]) / 3.0, e[i]);
  }
}

// A balance stage's gradual fissure opening (StageSpec::fissure_opening): every fissure
// particle carries the mark `mark` (1 -> 0 over the opening), so its pairs pass a fraction of
// the stress; at 0 they stop interacting and are frozen, as fissures seeded open are.
void Solver::State::open_fissures(double mark) {
  bool changed = false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (state[i] == static_cast<std::uint8_t>(ParticleState::Fissure) && xi[i] != mark)
      xi[i] = mark, changed = true;
  if (changed) refresh_lists();
}

// The accelerations of the present state (the first half kick's): at construction, and after
// the marks changed between steps. The rates loop fills the pair cache the forces loop reads;
// dt is held at 0 so nothing is advanced (the energy equation's half update).
void Solver::State::recompute_accelerations() {
  const double keep = dt;
  dt = 0.0;
  rates(*this);
  cache_stress_terms();
  forces(*this);
  dt = keep;
}

double Solver::State::max_speed_now() const {
  double v2 = 0.0;
  const auto n = static_cast<std::ptrdiff_t>(active.size());
#pragma omp parallel for schedule(static) reduction(max : v2)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = active[k];
    v2 = std::max(v2, vx[i] * vx[i] + vy[i] * vy[i]);
  }
  return std::sqrt(v2);
}

double Solver::State::next_dt() const {
  if (fixed_dt > 0) return fixed_dt;
  return scene.solver.courant * h / (cp + max_speed_now());
}

void Solver::State::check_blowup() const {
  const auto n = static_cast<std::ptrdiff_t>(active.size());
  std::size_t bad = std::numeric_limits<std::size_t>::max();
  const double vmax2 = max_speed * max_speed;
#pragma omp parallel for schedule(static) reduction(min : bad)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const Index i = active[k];
    const double v2 = vx[i] * vx[i] + vy[i] * vy[i];
    if (!(v2 <= vmax2) || !std::isfinite(sxx[i] + syy[i] + sxy[i] + szz[i] + rho[i]))
      bad = std::min<std::size_t>(bad, i);
  }
  if (bad == std::numeric_limits<std::size_t>::max()) return;
  std::ostringstream msg;
  msg << "numerical blow-up at step " << step + 1 << ": particle " << bad << " at (" << x[bad]
      << ", " << y[bad] << "): ";
  const double v = std::hypot(vx[bad], vy[bad]);
  if (!std::isfinite(v))
    msg << "velocity is not finite";
  else if (v > max_speed)
    msg << "speed " << v << " m/s exceeds the bound " << max_speed << " m/s (solver.max_speed)";
  else if (!std::isfinite(rho[bad]))
    msg << "density is not finite";
  else
    msg << "stress is not finite";
  msg << "; dt = " << dt << " s (solver.courant = " << scene.solver.courant << ")";
  throw BlowUpError(msg.str(), step + 1, bad);
}

// ---- Excavation and stages ------------------------------------------------------------------

namespace {

std::vector<char> tunnel_selection(const Scene& scene, const std::vector<std::string>& names,
                                   const std::vector<char>& opened) {
  std::vector<char> sel(scene.tunnels.size(), 0);
  for (std::size_t t = 0; t < scene.tunnels.size(); ++t) {
    const bool named = names.empty() ||
                       std::find(names.begin(), names.end(), scene.tunnels[t].name) != names.end();
    sel[t] = named && !opened[t];
  }
  return sel;
}

bool selected(const std::vector<char>& sel, std::int32_t t) {
  return t >= 0 && static_cast<std::size_t>(t) < sel.size() && sel[t];
}

// Rock particles next to the opening (within 1.5 dx of one of its particles), with the outward
// normal from the centroid of the tunnel they border.
void find_wall(Solver::State& s, const std::vector<char>& sel) {
  const std::size_t nt = sel.size();
  std::vector<double> cx(nt, 0.0), cy(nt, 0.0), cnt(nt, 0.0);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (s.state[i] != static_cast<std::uint8_t>(ParticleState::Tunnel) ||
        !selected(sel, s.tunnel[i]))
      continue;
    cx[s.tunnel[i]] += s.x[i], cy[s.tunnel[i]] += s.y[i], cnt[s.tunnel[i]] += 1;
  }
  s.wall.clear(), s.wall_nx.clear(), s.wall_ny.clear(), s.wall_x0.clear(), s.wall_y0.clear();
  const double lim2 = 2.25 * s.dx * s.dx;
  const auto& list = s.nbr.list();
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const auto st = static_cast<ParticleState>(s.state[i]);
    if (st == ParticleState::Tunnel || st == ParticleState::Boundary ||
        st == ParticleState::Excavated)
      continue;
    for (const Index j : list.of(i)) {
      if (s.state[j] != static_cast<std::uint8_t>(ParticleState::Tunnel) ||
          !selected(sel, s.tunnel[j]))
        continue;
      const double ddx = s.x[i] - s.x[j], ddy = s.y[i] - s.y[j];
      if (ddx * ddx + ddy * ddy > lim2) continue;
      const auto t = static_cast<std::size_t>(s.tunnel[j]);
      const double nx = s.x[i] - cx[t] / cnt[t], ny = s.y[i] - cy[t] / cnt[t];
      const double len = std::hypot(nx, ny);
      s.wall.push_back(static_cast<Index>(i));
      s.wall_nx.push_back(nx / len), s.wall_ny.push_back(ny / len);
      s.wall_x0.push_back(s.x[i]), s.wall_y0.push_back(s.y[i]);
      break;
    }
  }
}

double convergence(const Solver::State& s) {
  if (s.wall.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t k = 0; k < s.wall.size(); ++k) {
    const Index i = s.wall[k];
    sum -= (s.x[i] - s.wall_x0[k]) * s.wall_nx[k] + (s.y[i] - s.wall_y0[k]) * s.wall_ny[k];
  }
  return sum / double(s.wall.size());
}

}  // namespace

namespace {

// Tunnel particles of the selected tunnels become excavated (mark 0, at rest).
std::size_t remove_tunnel_particles(Solver::State& s, const std::vector<char>& sel) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (s.state[i] != static_cast<std::uint8_t>(ParticleState::Tunnel) ||
        !selected(sel, s.tunnel[i]))
      continue;
    s.state[i] = static_cast<std::uint8_t>(ParticleState::Excavated);
    s.xi[i] = 0.0;
    s.vx[i] = s.vy[i] = 0.0;
    s.prescribed[i] = 0;
    ++count;
  }
  for (std::size_t t = 0; t < sel.size(); ++t)
    if (sel[t]) s.opened[t] = 1;
  s.ramp.clear();
  s.refresh_lists();
  return count;
}

}  // namespace

std::size_t Solver::excavate(const std::vector<std::string>& tunnels) {
  State& s = *s_;
  const auto sel = tunnel_selection(s.scene, tunnels, s.opened);
  find_wall(s, sel);
  s.wall_p0 = 0.0;
  return remove_tunnel_particles(s, sel);
}

StageResult Solver::run_stage(const StageSpec& stage, const SolverHooks& hooks) {
  State& s = *s_;
  const auto t0 = std::chrono::steady_clock::now();
  // A run resumed inside this stage continues it: set-up done, result so far from the snapshot.
  const bool resuming = s.in_stage;
  s.in_stage = false;
  const long k0 = resuming ? s.stage_k + 1 : 1;
  StageResult res = resuming ? s.partial : StageResult{};
  if (!resuming)
    res.name = stage.name, res.kind = stage.kind, res.first_step = s.step, res.start_time = s.time;
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  s.damping = stage.damping;
  s.fracture = s.scene.solver.fracture && stage.fracture;
  const int every = s.scene.output.every, hist = s.scene.output.history_every;
  const long report = std::max<long>(1, stage.steps / 100);

  // Output time (StepProfile::output): history rows, frames, progress and checkpoints.
  struct OutputTimer {
    double& acc;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    ~OutputTimer() {
      acc += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  // Periodic rows and frames; the last step of a stage gets its row and frame below.
  auto after_step = [&](long k) {
    const OutputTimer timer{s.profile.output};
    if (k == stage.steps) {
      if (hooks.progress)
        hooks.progress({&stage, k, stage.steps, s.step, s.time, s.tensile, s.shear});
      return;
    }
    if (s.step % hist == 0 && (hooks.history || !s.ramp.empty())) {
      const HistoryRow row = history_row(stage.name);
      if (hooks.history) hooks.history(row);
      if (!s.ramp.empty()) res.ground_reaction.emplace_back(row.support_pressure, row.convergence);
    }
    if (hooks.frame && s.step % every == 0) hooks.frame(stage.name);
    if (hooks.progress && (k % report == 0 || k == stage.steps))
      hooks.progress({&stage, k, stage.steps, s.step, s.time, s.tensile, s.shear});
  };

  // Every output.checkpoint_every steps, or when a stop is requested: checkpoint (and stop).
  auto resume_point = [&](long k, int quiet) {
    if (k == stage.steps) return;  // the end of the stage is one (run())
    const long every_ck = s.scene.output.checkpoint_every;
    const int sig = hooks.stop ? hooks.stop() : 0;
    if (sig == 0 && (every_ck <= 0 || s.step % every_ck != 0)) return;
    const OutputTimer timer{s.profile.output};
    s.in_stage = true, s.stage_k = k, s.quiet = quiet, s.partial = res;
    s.partial.seconds = res.seconds + elapsed();
    if (hooks.checkpoint) hooks.checkpoint();
    s.in_stage = false;
    if (sig == 0) return;
    if (hooks.frame) hooks.frame("interrupted");
    throw Interrupted("interrupted by signal " + std::to_string(sig) + " at step " +
                          std::to_string(s.step) + " (stage " + stage.name + ")",
                      sig, s.step);
  };

  auto guarded = [&](auto&& body) {
    try {
      body();
    } catch (const BlowUpError&) {
      if (hooks.frame) hooks.frame("blowup");
      throw;
    }
  };

  if (stage.kind == StageKind::Excavate && stage.steps == 0) {
    res.excavated = excavate(stage.tunnels);  // sudden, as in the article
  } else if (stage.kind == StageKind::Excavate) {
    // Gradual: the tunnel particles carry a stress that ramps from its value now to
    // -support_pressure I (a fictitious support pressure without stiffness: they move with the
    // wall and their stress is prescribed); at the end they are removed, or stay as the support.
    const auto sel = tunnel_selection(s.scene, stage.tunnels, s.opened);
    if (!resuming) {
      find_wall(s, sel);
      s.ramp.clear(), s.ramp_sxx.clear(), s.ramp_syy.clear(), s.ramp_szz.clear();
      s.ramp_sxy.clear();
      double p0 = 0.0;
      for (std::size_t i = 0; i < s.p.size(); ++i) {
        if (s.state[i] != static_cast<std::uint8_t>(ParticleState::Tunnel) ||
            !selected(sel, s.tunnel[i]))
          continue;
        s.ramp.push_back(static_cast<Index>(i));
        s.ramp_sxx.push_back(s.sxx[i]), s.ramp_syy.push_back(s.syy[i]);
        s.ramp_szz.push_back(s.szz[i]), s.ramp_sxy.push_back(s.sxy[i]);
        p0 -= 0.5 * (s.sxx[i] + s.syy[i]);
        s.prescribed[i] = 1;
      }
      s.wall_p0 = s.ramp.empty() ? 0.0 : p0 / double(s.ramp.size());
      s.ramp_ps = stage.support_pressure;
      s.ramp_steps = stage.steps, s.ramp_done = 0;
    }
    guarded([&] {
      for (long k = k0; k <= stage.steps; ++k) {
        step();
        res.steps = k;
        after_step(k);
        resume_point(k, 0);
      }
    });
    {
      const HistoryRow row = history_row(stage.name);  // the end of the ramp
      res.ground_reaction.emplace_back(row.support_pressure, row.convergence);
    }
    if (stage.support_pressure == 0.0) {
      for (const Index i : s.ramp) s.prescribed[i] = 0;
      res.excavated = remove_tunnel_particles(s, sel);
    } else {
      for (std::size_t t = 0; t < sel.size(); ++t)
        if (sel[t]) s.opened[t] = 1;
      res.excavated = s.ramp.size();
    }
  } else {
    const long opening = stage.kind == StageKind::Balance ? stage.fissure_opening : 0;
    if (opening > 0 && !resuming) {  // the fissures start closed: the in-situ state at rest
      s.open_fissures(1.0);
      s.recompute_accelerations();
    }
    guarded([&] {
      int quiet = resuming ? s.quiet : 0;
      const double t_end = res.start_time + stage.duration;
      for (long k = k0; k <= stage.steps; ++k) {
        if (k <= opening) s.open_fissures(1.0 - double(k) / double(opening));
        step();
        res.steps = k;
        after_step(k);
        if (stage.duration > 0.0 && s.time >= t_end) break;  // run: its simulated time is up
        if (stage.kind == StageKind::Balance &&
            k >= opening) {  // at rest once the fissures are open
          quiet = s.max_speed_now() < stage.tolerance * s.vref ? quiet + 1 : 0;
          if (quiet >= stage.window) {
            res.stopped_early = k < stage.steps;
            break;
          }
        }
        resume_point(k, quiet);
      }
    });
  }
  res.tensile = s.tensile;
  res.shear = s.shear;
  res.convergence = convergence(s);
  res.seconds += elapsed();
  if (hooks.history) hooks.history(history_row(stage.name));
  if (hooks.frame) hooks.frame(stage.name);
  if (hooks.stage_end) hooks.stage_end(res);
  return res;
}

std::vector<StageResult> Solver::run(const SolverHooks& hooks) {
  State& s = *s_;
  if (!s.resumed) {
    if (hooks.frame) hooks.frame("initial");
    if (hooks.history) hooks.history(history_row("initial"));
  }
  const auto& stages = s.scene.stages;
  while (s.stage_index < stages.size()) {
    s.done.push_back(run_stage(stages[s.stage_index], hooks));
    s.stage_index += 1;
    if (hooks.checkpoint) hooks.checkpoint();  // the end of every stage is a resume point
    if (const int sig = hooks.stop ? hooks.stop() : 0; sig != 0)
      throw Interrupted("interrupted by signal " + std::to_string(sig) + " at step " +
                            std::to_string(s.step) + " (end of stage " + s.done.back().name + ")",
                        sig, s.step);
  }
  return s.done;
}

// ---- Accessors ------------------------------------------------------------------------------

HistoryRow Solver::history_row(const std::string& stage) const {
  const State& s = *s_;
  HistoryRow r;
  r.step = s.step, r.time = s.time, r.dt = s.dt, r.stage = stage;
  double ke = 0.0;  // serial: the same sum for any thread count
  for (std::size_t i = 0; i < s.p.size(); ++i)
    ke += 0.5 * s.m[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
  r.kinetic_energy = ke;
  r.max_speed = s.max_speed_now();
  r.tensile = s.tensile, r.shear = s.shear;
  if (!s.ramp.empty()) {
    const double lam = 1.0 - double(s.ramp_done) / double(s.ramp_steps);
    r.support_pressure = lam * s.wall_p0 + (1 - lam) * s.ramp_ps;
  } else {
    r.support_pressure = 0.0;
  }
  r.convergence = convergence(s);
  std::vector<std::uint8_t> moving(s.p.size());
  for (std::size_t i = 0; i < s.p.size(); ++i) moving[i] = !s.held[i] && s.xi[i] != 0.0;
  if (s.tl) {  // Saint Venant-Kirchhoff: V0 (lambda/2 tr(E)^2 + G E:E), the energy F derives from
    double w = 0.0;  // serial: the same sum for any thread count
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      if (!moving[i]) continue;
      const double tr = s.gxx[i] + s.gyy[i];
      const double ee = s.gxx[i] * s.gxx[i] + s.gyy[i] * s.gyy[i] + 2.0 * s.gxy[i] * s.gxy[i];
      w += s.m[i] / s.rho0 * (0.5 * s.lame * tr * tr + s.G * ee);
    }
    r.strain_energy = w;
  } else {
    r.strain_energy =
        detail::strain_energy(s.m, s.rho, s.sxx, s.syy, s.szz, s.sxy, s.K, s.G, moving);
  }
  if (!s.bc.empty()) r.regions = s.bc.read(s.m, s.ax, s.ay, s.ux, s.uy, s.xi);
  return r;
}

const Particles& Solver::particles() const {
  return s_->p;
}
Particles& Solver::particles() {
  return s_->p;
}
const StepProfile& Solver::profile() const {
  return s_->profile;
}
long Solver::step_count() const {
  return s_->step;
}
double Solver::time() const {
  return s_->time;
}
double Solver::dt() const {
  return s_->dt;
}
std::size_t Solver::tensile_failures() const {
  return s_->tensile;
}
std::size_t Solver::shear_failures() const {
  return s_->shear;
}
double Solver::reference_speed() const {
  return s_->vref;
}
double Solver::p_wave_speed() const {
  return s_->cp;
}
void Solver::set_fixed_dt(double dt) {
  s_->fixed_dt = dt;
  s_->dt = s_->next_dt();
}
std::vector<double> Solver::acceleration(int component) const {
  return component == 0 ? s_->ax : s_->ay;
}
std::array<double, 4> Solver::velocity_gradient(std::size_t i) {
  s_->rates(*s_);
  return {s_->lxx[i], s_->lxy[i], s_->lyx[i], s_->lyy[i]};
}

// ---- Checkpoints (checkpoint.hpp) -----------------------------------------------------------

SolverSnapshot Solver::snapshot() const {
  const State& s = *s_;
  SolverSnapshot c;
  c.particles = s.p;
  c.ax = s.ax, c.ay = s.ay, c.isolated = s.isolated, c.prescribed = s.prescribed;
  c.bxx = s.bxx, c.bxy = s.bxy, c.byx = s.byx, c.byy = s.byy;
  c.reference_x = s.x0, c.reference_y = s.y0;
  const auto bx = s.nbr.built_x(), by = s.nbr.built_y();
  c.neighbour_x.assign(bx.begin(), bx.end()), c.neighbour_y.assign(by.begin(), by.end());
  c.step = s.step, c.time = s.time, c.dt = s.dt, c.fixed_dt = s.fixed_dt;
  c.tensile = s.tensile, c.shear = s.shear;
  c.ramp = s.ramp, c.ramp_sxx = s.ramp_sxx, c.ramp_syy = s.ramp_syy, c.ramp_szz = s.ramp_szz;
  c.ramp_sxy = s.ramp_sxy, c.ramp_ps = s.ramp_ps;
  c.ramp_steps = s.ramp_steps, c.ramp_done = s.ramp_done;
  c.opened.assign(s.opened.begin(), s.opened.end());
  c.wall = s.wall, c.wall_nx = s.wall_nx, c.wall_ny = s.wall_ny;
  c.wall_x0 = s.wall_x0, c.wall_y0 = s.wall_y0, c.wall_p0 = s.wall_p0;
  c.stage_index = s.stage_index, c.stage_step = s.stage_k, c.in_stage = s.in_stage;
  c.quiet = s.quiet, c.partial = s.partial, c.done = s.done;
  return c;
}

void Solver::restore(const SolverSnapshot& c) {
  State& s = *s_;
  const std::size_t n = s.p.size();
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw InputError("checkpoint does not fit the scene: " + what);
  };
  need(c.particles.size() == n, "particle count " + std::to_string(c.particles.size()) +
                                    ", the solver has " + std::to_string(n));
  need(c.ax.size() == n && c.ay.size() == n && c.isolated.size() == n && c.prescribed.size() == n &&
           c.neighbour_x.size() == n && c.neighbour_y.size() == n,
       "per-particle arrays of the wrong length");
  need(c.bxx.size() == s.bxx.size() && c.bxy.size() == s.bxx.size() &&
           c.byx.size() == s.bxx.size() && c.byy.size() == s.bxx.size(),
       "kernel correction arrays of the wrong length");
  need(c.reference_x.size() == s.x0.size() && c.reference_y.size() == s.x0.size(),
       "total-Lagrangian reference positions of the wrong length");
  need(c.ramp_sxx.size() == c.ramp.size() && c.ramp_syy.size() == c.ramp.size() &&
           c.ramp_szz.size() == c.ramp.size() && c.ramp_sxy.size() == c.ramp.size(),
       "excavation ramp arrays of different lengths");
  need(c.wall_nx.size() == c.wall.size() && c.wall_ny.size() == c.wall.size() &&
           c.wall_x0.size() == c.wall.size() && c.wall_y0.size() == c.wall.size(),
       "wall arrays of different lengths");
  for (const auto i : c.ramp) need(i < n, "excavation ramp particle out of range");
  for (const auto i : c.wall) need(i < n, "wall particle out of range");
  need(c.opened.size() == s.opened.size(), "tunnel count");
  need(c.stage_index <= s.scene.stages.size(), "stage index");
  // Copy into the existing arrays: the solver's views point at them.
  for (const auto& f : field_registry()) {
    if (f.type == ValueType::Float64) {
      for (int k = 0; k < stored_components(f.shape); ++k) {
        const auto from = c.particles.real(f.id, k);
        std::copy(from.begin(), from.end(), s.p.real(f.id, k).begin());
      }
    } else if (f.type == ValueType::Int32) {
      const auto from = c.particles.int32(f.id);
      std::copy(from.begin(), from.end(), s.p.int32(f.id).begin());
    } else {
      const auto from = c.particles.uint8(f.id);
      std::copy(from.begin(), from.end(), s.p.uint8(f.id).begin());
    }
  }
  s.ax = c.ax, s.ay = c.ay, s.isolated = c.isolated, s.prescribed = c.prescribed;
  s.bxx = c.bxx, s.bxy = c.bxy, s.byx = c.byx, s.byy = c.byy;
  s.x0 = c.reference_x, s.y0 = c.reference_y;
  s.nbr.build(c.neighbour_x, c.neighbour_y, std::sqrt(s.support2), s.skin);
  s.step = c.step, s.time = c.time, s.dt = c.dt, s.fixed_dt = c.fixed_dt;
  s.tensile = c.tensile, s.shear = c.shear;
  s.ramp = c.ramp, s.ramp_sxx = c.ramp_sxx, s.ramp_syy = c.ramp_syy, s.ramp_szz = c.ramp_szz;
  s.ramp_sxy = c.ramp_sxy, s.ramp_ps = c.ramp_ps;
  s.ramp_steps = c.ramp_steps, s.ramp_done = c.ramp_done;
  s.opened.assign(c.opened.begin(), c.opened.end());
  s.wall = c.wall, s.wall_nx = c.wall_nx, s.wall_ny = c.wall_ny;
  s.wall_x0 = c.wall_x0, s.wall_y0 = c.wall_y0, s.wall_p0 = c.wall_p0;
  s.stage_index = c.stage_index, s.stage_k = c.stage_step, s.in_stage = c.in_stage;
  s.quiet = c.quiet, s.partial = c.partial, s.done = c.done;
  s.resumed = true;
  s.refresh_lists();       // active and drifting particles, mark roles
  s.cache_stress_terms();  // sigma / rho^2 as the last step left them
  if (s.tl) {
    s.tl_reference();  // the initial neighbours and L0, from the stored initial positions
    s.rates(s);        // F, the stress and P L0 / rho0^2 from the restored displacement
  }
}

}  // namespace ikspes
