// Particle seeding (SPEC §3-§5). Plain C++: the outline and fissure tests come from outline.hpp
// and fissures.hpp.
#include "ikspes/geometry/seed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "ikspes/error.hpp"
#include "ikspes/geometry/fissures.hpp"
#include "ikspes/geometry/outline.hpp"
#include "ikspes/geometry/random.hpp"

namespace ikspes::geometry {

namespace {

std::string num(double v, int digits = 12) {
  std::ostringstream o;
  o.precision(digits);
  o << v;
  return o.str();
}

// The lattice: node (i, j), i in [-L, nx + L), j in [-L, ny + L); 0 <= i < nx, 0 <= j < ny is the
// model, the rest the boundary layers.
struct Plan {
  bool hex = false;
  double dx = 0.0, dy = 0.0;
  Vec2 origin;
  double y_first = 0.0;  // y of row 0
  long nx = 0, ny = 0, layers = 0;

  // Square: cell centres origin + (i + 1/2) dx. Hexagonal: odd rows shifted by dx/2 (j & 1
  // continues the pattern into negative rows), so an odd row's last node is on the right edge.
  double row_shift(long j) const { return (hex && (j & 1) != 0) ? 0.5 : 0.0; }
  double x(long i, long j) const {
    return origin.x + (static_cast<double>(i) + 0.5 + row_shift(j)) * dx;
  }
  double y(long j) const { return y_first + static_cast<double>(j) * dy; }
  double cell_area() const { return dx * dy; }
  std::size_t interior() const { return static_cast<std::size_t>(nx) * ny; }
  std::size_t total() const {
    return static_cast<std::size_t>(nx + 2 * layers) * static_cast<std::size_t>(ny + 2 * layers);
  }
};

// Columns or rows: the count `extent / step` must be an integer (to 1e-9 relative).
long tiling_count(double extent, double step, const std::string& src, const char* what) {
  const double q = extent / step;
  const double n = std::round(q);
  if (std::abs(q - n) > 1e-9 * q)
    throw InputError(src + ": discretisation.spacing: " + num(step) +
                     " m does not tile the model " + what + " " + num(extent) + " m (" +
                     num(extent) + " / " + num(step) + " = " + num(q) + ", not an integer)");
  return static_cast<long>(n);
}

Plan plan_lattice(const Scene& scene) {
  const std::string& src = scene.source;
  const auto& d = scene.discretisation;
  if (!std::isfinite(d.spacing) || !(d.spacing > 0.0))
    throw InputError(src + ": discretisation.spacing: must be > 0, got " + num(d.spacing));
  const Vec2 size = scene.domain.size;
  if (!std::isfinite(size.x) || !std::isfinite(size.y) || !(size.x > 0.0) || !(size.y > 0.0))
    throw InputError(src + ": domain.size: must be positive, got " + num(size.x) + " x " +
                     num(size.y));
  if (!std::isfinite(scene.domain.origin.x) || !std::isfinite(scene.domain.origin.y))
    throw InputError(src + ": domain.origin: must be finite");
  if (d.boundary_layers < 0)
    throw InputError(src + ": discretisation.boundary_layers: must be >= 0, got " +
                     std::to_string(d.boundary_layers));
  // Far beyond kMaxParticles, but keeps the integer conversions below defined.
  constexpr double kMaxPerSide = 1e12;
  Plan p;
  p.hex = d.lattice == Lattice::Hexagonal;
  p.dx = d.spacing;
  p.dy = p.hex ? d.spacing * std::sqrt(3.0) / 2.0 : d.spacing;
  p.origin = scene.domain.origin;
  p.layers = d.boundary_layers;
  if (size.x / p.dx > kMaxPerSide || size.y / p.dy > kMaxPerSide)
    throw InputError(src + ": discretisation.spacing: " + num(p.dx) + " m is too small for a " +
                     num(size.x) + " m x " + num(size.y) + " m model");
  p.nx = tiling_count(size.x, p.dx, src, "width");
  if (p.hex) {
    // Rows dx sqrt(3)/2 apart do not tile a given height in general: as many rows as fit,
    // centred in the height.
    p.ny = static_cast<long>(std::floor(size.y / p.dy + 1e-9));
    p.y_first = p.origin.y + 0.5 * (size.y - static_cast<double>(p.ny - 1) * p.dy);
  } else {
    p.ny = tiling_count(size.y, p.dy, src, "height");
    p.y_first = p.origin.y + 0.5 * p.dy;
  }
  if (p.nx < 2 || p.ny < 2)
    throw InputError(src + ": discretisation.spacing: " + num(p.dx) + " m leaves " +
                     std::to_string(p.nx) + " x " + std::to_string(p.ny) + " particles in the " +
                     num(size.x) + " m x " + num(size.y) +
                     " m model; at least 2 per side are needed");
  return p;
}

void check_inputs(const Scene& scene) {
  const std::string& src = scene.source;
  const auto& m = scene.material;
  if (!std::isfinite(m.density) || !(m.density > 0.0))
    throw InputError(src + ": material.density: must be > 0, got " + num(m.density));
  // Strengths scale with ucs_i / ucs (SPEC §4).
  if (!std::isfinite(m.ucs) || !(m.ucs > 0.0))
    throw InputError(src + ": material.ucs: must be > 0, got " + num(m.ucs));
  const double md = scene.fissures.mark_distance;
  if (!std::isfinite(md) || md < 0.0)
    throw InputError(src + ": fissures.mark_distance: must be >= 0, got " + num(md));
  const auto& h = scene.heterogeneity;
  if (h.enabled && !(h.weibull_modulus > 0.0))  // +inf is allowed: homogeneous
    throw InputError(src + ": heterogeneity.weibull_modulus: must be > 0, got " +
                     num(h.weibull_modulus));
}

// Node index range [lo, hi] along one axis covering the coordinate interval [a, b] for nodes
// at base + (k + off) * step, clamped to [kmin, kmax]; one node of slack on each side absorbs
// rounding (the exact test is done on the node itself).
void node_range(double a, double b, double base, double off, double step, long kmin, long kmax,
                long& lo, long& hi) {
  lo = std::max(kmin, static_cast<long>(std::floor((a - base) / step - off)) - 1);
  hi = std::min(kmax, static_cast<long>(std::ceil((b - base) / step - off)) + 1);
}

// Tunnel: interior particles inside an outline get state tunnel and the outline's index (the
// first outline wins); tested only within each outline's bounding box.
void mark_tunnels(const Plan& p, const std::vector<Outline>& tunnels, Particles& parts) {
  const auto px = parts.real(Field::Position, 0), py = parts.real(Field::Position, 1);
  const auto index = parts.int32(Field::Tunnel);
  for (std::size_t t = 0; t < tunnels.size(); ++t) {
    const Outline& o = tunnels[t];
    if (o.vertices.empty()) continue;
    Box bb{o.vertices.front(), o.vertices.front()};
    for (const Vec2& v : o.vertices) {
      bb.min = {std::min(bb.min.x, v.x), std::min(bb.min.y, v.y)};
      bb.max = {std::max(bb.max.x, v.x), std::max(bb.max.y, v.y)};
    }
    long j0 = 0, j1 = 0;
    node_range(bb.min.y, bb.max.y, p.y_first, 0.0, p.dy, 0, p.ny - 1, j0, j1);
    for (long j = j0; j <= j1; ++j) {
      long i0 = 0, i1 = 0;
      node_range(bb.min.x, bb.max.x, p.origin.x, 0.5 + p.row_shift(j), p.dx, 0, p.nx - 1, i0, i1);
      for (long i = i0; i <= i1; ++i) {
        const auto k = static_cast<std::size_t>(j * p.nx + i);
        if (parts.state(k) == ParticleState::Intact && contains(o, {px[k], py[k]})) {
          parts.set_state(k, ParticleState::Tunnel);
          index[k] = static_cast<std::int32_t>(t);
        }
      }
    }
  }
}

// Fissures (SPEC §3): interior, non-tunnel particles within distance r of a segment get state
// fissure and mark 0. Per lattice row, only the nodes near the part of the segment within r of
// that row are tested, so the cost follows the band's area, not the segment's bounding box.
void mark_fissures(const Plan& p, const std::vector<Segment>& fissures, double r,
                   Particles& parts) {
  const auto px = parts.real(Field::Position, 0), py = parts.real(Field::Position, 1);
  const auto mark = parts.real(Field::Mark);
  const double r2 = r * r;
  for (const Segment& s : fissures) {
    const double ylo = std::min(s.a.y, s.b.y), yhi = std::max(s.a.y, s.b.y);
    long j0 = 0, j1 = 0;
    node_range(ylo - r, yhi + r, p.y_first, 0.0, p.dy, 0, p.ny - 1, j0, j1);
    for (long j = j0; j <= j1; ++j) {
      // A point of the row within r of the segment is within r (in x) of a segment point
      // whose y is within r of the row.
      const double yr = p.y(j);
      double xa = 0.0, xb = 0.0;
      if (s.a.y == s.b.y) {
        xa = s.a.x;
        xb = s.b.x;
      } else {
        const double t0 = std::clamp((yr - r - s.a.y) / (s.b.y - s.a.y), 0.0, 1.0);
        const double t1 = std::clamp((yr + r - s.a.y) / (s.b.y - s.a.y), 0.0, 1.0);
        xa = s.a.x + t0 * (s.b.x - s.a.x);
        xb = s.a.x + t1 * (s.b.x - s.a.x);
      }
      long i0 = 0, i1 = 0;
      node_range(std::min(xa, xb) - r, std::max(xa, xb) + r, p.origin.x, 0.5 + p.row_shift(j), p.dx,
                 0, p.nx - 1, i0, i1);
      for (long i = i0; i <= i1; ++i) {
        const auto k = static_cast<std::size_t>(j * p.nx + i);
        if (parts.state(k) != ParticleState::Intact) continue;  // tunnel takes precedence
        if (squared_distance({px[k], py[k]}, s) <= r2) {
          parts.set_state(k, ParticleState::Fissure);
          mark[k] = 0.0;
        }
      }
    }
  }
}

// SPEC §4: ucs_i from Weibull, one draw per particle in index order (boundary too, so the
// stream does not depend on the geometry); tensile strength and cohesion in fixed ratio to it.
void assign_strengths(const Scene& scene, Particles& parts) {
  const auto& mat = scene.material;
  const auto& het = scene.heterogeneity;
  const auto ucs = parts.real(Field::Ucs);
  const auto ten = parts.real(Field::TensileStrength);
  const auto coh = parts.real(Field::Cohesion);
  if (het.enabled) {
    const double m = het.weibull_modulus;
    // The mean of Weibull(x0, m) is x0 Gamma(1 + 1/m).
    const double scale =
        het.ucs_is == WeibullParameter::Scale ? mat.ucs : mat.ucs / std::tgamma(1.0 + 1.0 / m);
    StrengthRng rng(het.seed);
    for (double& u : ucs) u = weibull_inverse(rng.uniform(), scale, m);  // eq. 18
  } else {
    std::fill(ucs.begin(), ucs.end(), mat.ucs);
  }
  for (std::size_t k = 0; k < ucs.size(); ++k) {
    const double ratio = ucs[k] / mat.ucs;
    ten[k] = mat.tensile_strength * ratio;
    coh[k] = mat.cohesion * ratio;
  }
}

}  // namespace

std::size_t estimate_particle_count(const Scene& scene) {
  const Plan p = plan_lattice(scene);
  // nx and ny are each below 1e12, but their product may not fit: saturate.
  const double n =
      static_cast<double>(p.nx + 2 * p.layers) * static_cast<double>(p.ny + 2 * p.layers);
  if (n >= static_cast<double>(std::numeric_limits<std::size_t>::max()))
    return std::numeric_limits<std::size_t>::max();
  return p.total();
}

namespace {

// Per particle, besides the registry fields: the solver's per-step arrays (accelerations, rates,
// velocity gradient, kernel correction, sigma/rho^2, artificial stress, marks, excavation ramps,
// wall data: 28 doubles), the cell list (cell, order, sorted x and y, sort scratch: 28 bytes)
// and the neighbour search's positions at the last build (2 doubles).
constexpr double kSolverBytes = 28 * 8 + 28 + 2 * 8;
// The process before any particle (VTK, CGAL, OpenMP runtime), and slack.
constexpr double kBaseBytes = 64e6;

std::string gigabytes(double bytes) {
  if (bytes >= 1e12) return num(bytes / 1e12, 3) + " TB";
  return bytes >= 1e9 ? num(bytes / 1e9, 3) + " GB" : num(bytes / 1e6, 3) + " MB";
}

// A number from "Key:   123 kB" in /proc/meminfo, in bytes.
std::optional<double> meminfo(const std::string& key) {
  std::ifstream in("/proc/meminfo");
  for (std::string k; in >> k;) {
    double v = 0.0;
    std::string unit;
    in >> v >> unit;
    if (k == key + ":") return v * (unit == "kB" ? 1024.0 : 1.0);
  }
  return std::nullopt;
}

std::optional<double> file_number(const char* path) {
  std::ifstream in(path);
  double v = 0.0;
  if (in >> v) return v;  // "max" (no limit) does not parse
  return std::nullopt;
}

}  // namespace

MemoryEstimate estimate_memory(const Scene& scene, std::size_t particles) {
  const auto& d = scene.discretisation;
  const double dx = d.spacing;
  const double cell = d.lattice == Lattice::Hexagonal ? dx * dx * std::sqrt(3.0) / 2.0 : dx * dx;
  const double radius = 2.0 * d.smoothing_ratio * dx + scene.solver.neighbour_skin * dx;
  MemoryEstimate m;
  m.particles = particles;
  m.neighbours = M_PI * radius * radius / cell;
  const double fields = static_cast<double>(Particles::bytes_per_particle());
  // The list and the build's per-thread stores (4-byte indices each), offsets and owners.
  const double neighbour_bytes = 2.0 * 4.0 * m.neighbours + 3 * 4.0;
  // A frame copies the output fields into VTK arrays (at most the registry again), and the
  // positions (3 doubles), vertex offsets and connectivity (2 x 8 bytes).
  m.bytes_per_particle = 2.0 * fields + 40.0 + kSolverBytes + neighbour_bytes;
  m.bytes = static_cast<double>(particles) * m.bytes_per_particle + kBaseBytes;
  if (scene.fissures.source == FissureSource::Random)
    m.bytes += static_cast<double>(scene.fissures.count) * kBytesPerFissure;
  return m;
}

MemoryEstimate estimate_memory(const Scene& scene) {
  return estimate_memory(scene, estimate_particle_count(scene));
}

double available_memory() {
  double avail = std::numeric_limits<double>::infinity();
  if (auto v = meminfo("MemAvailable")) avail = std::min(avail, *v);
  const auto max = file_number("/sys/fs/cgroup/memory.max");
  const auto cur = file_number("/sys/fs/cgroup/memory.current");
  if (max && cur) avail = std::min(avail, std::max(0.0, *max - *cur));
  if (const char* env = std::getenv("IKSPES_MEMORY_LIMIT"); env && *env) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && *end == '\0' && v >= 0.0) avail = std::min(avail, v);
  }
  return avail;
}

void check_memory(const Scene& scene, std::size_t particles) {
  const MemoryEstimate m = estimate_memory(scene, particles);
  const double avail = available_memory();
  const bool too_many = particles > kMaxParticles;
  if (!too_many && m.bytes <= avail) return;
  std::string msg =
      scene.source + ": discretisation.spacing: " + num(scene.discretisation.spacing) +
      " m gives " +
      (particles == std::numeric_limits<std::size_t>::max() ? std::string("more than 10^19")
                                                            : std::to_string(particles)) +
      " particles, needing about " + gigabytes(m.bytes) + " (" + num(m.bytes_per_particle, 4) +
      " bytes per particle with " + num(m.neighbours, 3) + " neighbours each)";
  if (too_many)
    msg += "; more than the " + std::to_string(kMaxParticles) +
           " particles the neighbour list can index";
  else
    msg += "; only " + gigabytes(avail) + " of memory are available";
  throw InputError(msg);
}

Particles seed_particles(const Scene& scene, const GeometrySet& geometry, SeedCounts* counts) {
  const Plan p = plan_lattice(scene);
  const std::size_t n = estimate_particle_count(scene);
  check_memory(scene, n);
  check_inputs(scene);

  Particles parts(n);  // zero-filled: velocity, displacement, energy, mode none, state intact
  const auto px = parts.real(Field::Position, 0), py = parts.real(Field::Position, 1);
  std::size_t k = 0;
  for (long j = 0; j < p.ny; ++j)
    for (long i = 0; i < p.nx; ++i, ++k) px[k] = p.x(i, j), py[k] = p.y(j);
  for (long j = -p.layers; j < p.ny + p.layers; ++j)
    for (long i = -p.layers; i < p.nx + p.layers; ++i) {
      if (j >= 0 && j < p.ny && i >= 0 && i < p.nx) continue;
      px[k] = p.x(i, j), py[k] = p.y(j);
      parts.set_state(k++, ParticleState::Boundary);
    }

  const double volume = p.cell_area();
  const auto& mat = scene.material;
  std::fill_n(parts.real(Field::Volume).begin(), n, volume);
  std::fill_n(parts.real(Field::Density).begin(), n, mat.density);
  std::fill_n(parts.real(Field::Mass).begin(), n, mat.density * volume);
  std::fill_n(parts.real(Field::Mark).begin(), n, 1.0);
  std::fill_n(parts.int32(Field::FailureStep).begin(), n, -1);
  std::fill_n(parts.int32(Field::Tunnel).begin(), n, -1);  // outside every tunnel
  // SPEC §5: the whole rock starts at the in-situ stress (tension positive).
  std::fill_n(parts.real(Field::Stress, kXX).begin(), n, scene.in_situ.sxx);
  std::fill_n(parts.real(Field::Stress, kYY).begin(), n, scene.in_situ.syy);
  std::fill_n(parts.real(Field::Stress, kZZ).begin(), n, scene.in_situ.szz);
  std::fill_n(parts.real(Field::Stress, kXY).begin(), n, scene.in_situ.sxy);

  mark_tunnels(p, geometry.tunnels, parts);
  mark_fissures(p, geometry.fissures, scene.fissures.mark_distance, parts);
  assign_strengths(scene, parts);

  if (counts) {
    counts->interior = p.interior();
    counts->boundary = n - p.interior();
    counts->tunnel = parts.count(ParticleState::Tunnel);
    counts->fissure = parts.count(ParticleState::Fissure);
    counts->nx = static_cast<std::size_t>(p.nx);
    counts->ny = static_cast<std::size_t>(p.ny);
  }
  return parts;
}

}  // namespace ikspes::geometry
