// analyse_run: the run folder read and checked, the damage graph built, then the damage zone of
// each tunnel and the clusters away from the walls (docs/REPORT.md defines every number).
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <span>

#include "ikspes/error.hpp"
#include "ikspes/geometry/fissures.hpp"
#include "ikspes/geometry/outline.hpp"
#include "ikspes/io/vtk_files.hpp"
#include "ikspes/neighbours.hpp"
#include "ikspes/particles.hpp"
#include "ikspes/post/report.hpp"
#include "ikspes/scene.hpp"
#include "report_files.hpp"

namespace ikspes::report {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

// ---------------------------------------------------------------------------------------------
// Geometry helpers

double distance_to_outline(const Outline& o, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = o.vertices.size();
  for (std::size_t k = 0; k < n; ++k)
    best = std::min(best, geometry::squared_distance(p, {o.vertices[k], o.vertices[(k + 1) % n]}));
  return std::sqrt(best);
}

// Half the width of a particle's cell of volume V, sqrt V / 2: a damaged particle's depth is
// how far its cell reaches from the wall, its centre's distance plus this. The zone's area counts
// whole cells (the sum of V), so its depth does too; the centre alone lies on average half a
// spacing inside the damaged rock it stands for.
double half_cell(double volume) {
  return 0.5 * std::sqrt(std::max(volume, 0.0));
}

Vec2 centroid(const Outline& o, double& area) {
  double a = 0.0, cx = 0.0, cy = 0.0;
  const std::size_t n = o.vertices.size();
  const Vec2 r = o.vertices.front();  // relative coordinates against round-off
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p{o.vertices[k].x - r.x, o.vertices[k].y - r.y};
    const Vec2 q{o.vertices[(k + 1) % n].x - r.x, o.vertices[(k + 1) % n].y - r.y};
    const double c = p.x * q.y - q.x * p.y;
    a += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
  }
  area = 0.5 * a;
  if (a == 0.0) return r;
  return {r.x + cx / (3.0 * a), r.y + cy / (3.0 * a)};
}

double wrap360(double a) {
  a = std::fmod(a, 360.0);
  if (a < 0) a += 360.0;
  return a >= 360.0 ? 0.0 : a;
}
double wrap180(double a) {
  a = std::fmod(a, 180.0);
  if (a < 0) a += 180.0;
  return a >= 180.0 ? 0.0 : a;
}
// Angle between two axes (directions without sign), [0, 90].
double axis_angle(double a_deg, double b_deg) {
  const double d = wrap180(a_deg - b_deg);
  return std::min(d, 180.0 - d);
}
// Clock hours of the two ends of an axis given counter-clockwise from +x.
std::array<int, 2> axis_hours(double axis_deg) {
  return {clock_hour(wrap360(90.0 - axis_deg)), clock_hour(wrap360(270.0 - axis_deg))};
}

StressDirections stress_directions(const InSituStress& s) {
  StressDirections d;
  d.sxx = -s.sxx;  // the scene holds tension positive
  d.syy = -s.syy;
  d.sxy = -s.sxy;
  const double p = 0.5 * (d.sxx + d.syy), h = 0.5 * (d.sxx - d.syy);
  const double r = std::hypot(h, d.sxy);
  d.sigma1 = p + r;
  d.sigma3 = p - r;
  d.sigma1_deg = r == 0.0 ? 0.0 : wrap180(0.5 * std::atan2(d.sxy, h) * kDeg);
  d.sigma3_deg = wrap180(d.sigma1_deg + 90.0);
  d.hoop_max = 3.0 * d.sigma1 - d.sigma3;
  d.hoop_min = 3.0 * d.sigma3 - d.sigma1;
  d.hoop_peak_hours = axis_hours(d.sigma3_deg);
  d.sigma1_hours = axis_hours(d.sigma1_deg);
  return d;
}

bool is_failed(ParticleState s) {
  return s == ParticleState::TensileFailed || s == ParticleState::ShearFailed;
}

// ---------------------------------------------------------------------------------------------
// Connectivity: a breadth-first search over the damage graph (failed particles, fissure
// particles, openings), where a chain may pass through at most `hops` consecutive fissure
// particles. Concatenating two chains at a failed particle resets the count, so "connected" is
// an equivalence on failed particles and clusters are well defined.

enum class Node : std::uint8_t { Failed, Fissure, Opening };

struct Graph {
  std::vector<std::size_t> particle;  // node -> particle index
  std::vector<Node> kind;
  std::vector<int> opening;  // tunnel index of an opening node, else -1
  NeighbourList links;
};

constexpr int kUnreached = std::numeric_limits<int>::max();

// From `sources` (fissure run 0), never entering opening nodes. Returns per node the shortest
// fissure run on arrival (kUnreached if not reached).
void search(const Graph& g, const std::vector<std::uint32_t>& sources, int hops,
            std::vector<int>& best) {
  std::deque<std::uint32_t> queue;
  for (const auto s : sources) {
    best[s] = 0;
    queue.push_back(s);
  }
  while (!queue.empty()) {
    const std::uint32_t u = queue.front();
    queue.pop_front();
    for (const std::uint32_t v : g.links.of(u)) {
      if (g.kind[v] == Node::Opening) continue;
      const int run =
          g.kind[v] == Node::Failed ? 0 : (g.kind[u] == Node::Fissure ? best[u] : 0) + 1;
      if (run > hops || run >= best[v]) continue;
      best[v] = run;
      queue.push_back(v);
    }
  }
}

}  // namespace

double clock_angle_deg(Vec2 d) {
  return wrap360(std::atan2(d.x, d.y) * kDeg);
}

int clock_hour(double clock_deg) {
  const int h = static_cast<int>(std::floor(wrap360(clock_deg + 15.0) / 30.0)) % 12;
  return h == 0 ? 12 : h;
}

namespace {

void check_run_folder(const fs::path& run_dir, const Options& options) {
  if (!fs::exists(run_dir)) throw InputError(run_dir.string() + ": no such run folder");
  if (!fs::is_directory(run_dir))
    throw InputError(run_dir.string() + ": not a run folder (not a directory)");
  for (const char* name : {"scene.json", "geometry.vtp", "result.pvd", "history.csv"})
    if (!fs::is_regular_file(run_dir / name))
      throw InputError((run_dir / name).string() + ": missing (not a run folder made by " +
                       "`ikspes run` or `ikspes-solve`?)");
  if (!fs::is_regular_file(run_dir / "summary.json"))
    throw InputError((run_dir / "summary.json").string() +
                     ": missing (the run has not finished, or failed)");
  if (!(options.link_factor > 0.0) || options.fissure_hops < 0)
    throw InputError("report options: link factor must be > 0 and fissure hops >= 0");
}

GeometrySet read_outlines(const fs::path& run_dir) {
  GeometrySet geometry = io::read_geometry_vtp(run_dir / "geometry.vtp");
  if (geometry.tunnels.empty())
    throw InputError((run_dir / "geometry.vtp").string() + ": holds no tunnel outline");
  for (std::size_t k = 0; k < geometry.tunnels.size(); ++k)
    if (geometry.tunnels[k].vertices.size() < 3)
      throw InputError((run_dir / "geometry.vtp").string() + ": tunnel outline " +
                       std::to_string(k) + " has fewer than 3 vertices");
  return geometry;
}

// The last frame of result.pvd; the frame's name, count and time go into the run statistics.
Particles read_final_frame(const fs::path& run_dir, RunStats& stats) {
  const auto pvd = read_pvd(run_dir / "result.pvd");
  const fs::path frame_rel = pvd.back().file;
  const fs::path frame = run_dir / frame_rel;
  if (!fs::is_regular_file(frame))
    throw InputError((run_dir / "result.pvd").string() + ": lists " + frame_rel.string() +
                     ", which does not exist");
  Particles p = io::read_particles_vtu(frame);
  stats.frame = frame_rel;
  stats.frames = pvd.size();
  stats.final_time = pvd.back().time;
  return p;
}

void check_tunnel_indices(const Particles& p, int outlines, const fs::path& frame) {
  const auto tunnel = p.int32(Field::Tunnel);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (tunnel[i] < -1 || tunnel[i] >= outlines)
      throw InputError(frame.string() + ": array 'tunnel' holds " + std::to_string(tunnel[i]) +
                       " at index " + std::to_string(i) + ", but geometry.vtp has " +
                       std::to_string(outlines) + " tunnel outline(s)");
}

// The final frame and what the analysis asks of each particle.
struct Frame {
  const Particles& p;
  std::span<const double> xs, ys;
  std::span<const double> volume, damage;
  std::span<const std::uint8_t> mode;
  explicit Frame(const Particles& particles)
      : p(particles),
        xs(p.real(Field::Position, 0)),
        ys(p.real(Field::Position, 1)),
        volume(p.real(Field::Volume)),
        damage(p.real(Field::Damage)),
        mode(p.uint8(Field::FailureMode)) {}
  Vec2 position(std::size_t i) const { return {xs[i], ys[i]}; }
  // Damaged: D > 0 (the damage model) or failed (either model).
  bool is_damaged(std::size_t i) const { return damage[i] > 0.0 || is_failed(p.state(i)); }
  bool is_shear(std::size_t i) const {
    return p.state(i) == ParticleState::ShearFailed ||
           (p.state(i) != ParticleState::TensileFailed &&
            mode[i] == static_cast<std::uint8_t>(FailureMode::Shear));
  }
};

// Which opening holds each particle: the `tunnel` array, or the outline (a failed particle the
// array says is outside but lies within an outline still went with the excavation). Counts the
// particles by state on the way.
std::vector<int> openings(const Frame& f, const GeometrySet& geometry, Report& r) {
  const auto tunnel = f.p.int32(Field::Tunnel);
  const int outlines = static_cast<int>(geometry.tunnels.size());
  std::vector<int> inside(f.p.size(), -1);
  for (std::size_t i = 0; i < f.p.size(); ++i) {
    ++r.states[static_cast<std::size_t>(f.p.state(i))];
    inside[i] = tunnel[i];
    if (inside[i] < 0 && is_failed(f.p.state(i)))
      for (int k = 0; k < outlines; ++k)
        if (geometry::contains(geometry.tunnels[static_cast<std::size_t>(k)], f.position(i))) {
          inside[i] = k;
          break;
        }
  }
  return inside;
}

// The damage graph: the damage nodes (`damaged(i)`: the failed particles, or every damaged
// one), fissure particles and openings, linked closer than link_distance.
template <class Damaged>
Graph damage_graph(const Frame& f, const std::vector<int>& inside, double link_distance,
                   Damaged damaged) {
  Graph g;
  std::vector<double> gx, gy;
  for (std::size_t i = 0; i < f.p.size(); ++i) {
    const ParticleState s = f.p.state(i);
    Node kind;
    if (inside[i] >= 0) {
      kind = Node::Opening;
    } else if (damaged(i)) {
      kind = Node::Failed;
    } else if (s == ParticleState::Fissure) {
      kind = Node::Fissure;
    } else {
      continue;
    }
    g.particle.push_back(i);
    g.kind.push_back(kind);
    g.opening.push_back(kind == Node::Opening ? inside[i] : -1);
    gx.push_back(f.xs[i]);
    gy.push_back(f.ys[i]);
  }
  g.links = find_neighbours(gx, gy, link_distance);
  return g;
}

// The particles outside the openings in physical units (Report's areas), and the failed ones
// inside an opening.
void measure_areas(const Frame& f, const std::vector<int>& inside, Report& r) {
  for (std::size_t i = 0; i < f.p.size(); ++i) {
    const bool failed = is_failed(f.p.state(i));
    if (inside[i] >= 0) {
      if (failed) ++r.failed_inside;
      continue;
    }
    const double v = f.volume[i], d = failed ? 1.0 : f.damage[i];
    if (failed) r.failed_area_m2 += v;
    if (d > 0.0) r.damaged_area_m2 += v, r.damage_weighted_area_m2 += d * v;
  }
}

// One failed particle of a tunnel's damage zone: its sector, the deepest damage, the sums of
// the depth-weighted axial mean.
struct AxisSums {
  double c2 = 0.0, s2 = 0.0, wsum = 0.0;
};
void add_to_zone(const Frame& f, std::size_t i, const Outline& o, const StressDirections& stress,
                 TunnelDamage& t, AxisSums& axis) {
  const Vec2 pos = f.position(i);
  const Vec2 d{pos.x - t.centre.x, pos.y - t.centre.y};
  const double clock = clock_angle_deg(d);
  const int hour = clock_hour(clock);
  const double depth = distance_to_outline(o, pos) + half_cell(f.volume[i]);
  Sector& sec = t.sectors[static_cast<std::size_t>(hour % 12)];
  sec.depth = std::max(sec.depth, depth);
  const bool shear = f.is_shear(i);
  ++(shear ? sec.shear : sec.tensile);
  ++(shear ? t.shear : t.tensile);
  const double angle = wrap360(90.0 - clock);
  axis.c2 += depth * std::cos(2.0 * angle / kDeg);
  axis.s2 += depth * std::sin(2.0 * angle / kDeg);
  axis.wsum += depth;
  if (!t.deepest.any || depth > t.deepest.depth) {
    t.deepest.any = true;
    t.deepest.depth = depth;
    t.deepest.position = pos;
    t.deepest.hour = hour;
    t.deepest.clock_deg = clock;
    t.deepest.angle_deg = angle;
    t.deepest.to_sigma1_deg = axis_angle(angle, stress.sigma1_deg);
    t.deepest.to_sigma3_deg = axis_angle(angle, stress.sigma3_deg);
    t.deepest.mode = shear ? "shear" : "tensile";
  }
}

// Damage connected to tunnel k's wall: chains starting at its opening. Marks the failed nodes
// it reaches in `connected`.
TunnelDamage tunnel_damage(const Frame& f, const Graph& g, const Outline& o, int k, int hops,
                           const StressDirections& stress, std::vector<char>& connected) {
  const std::size_t nodes = g.particle.size();
  TunnelDamage t;
  t.index = k;
  t.name = o.name.empty() ? "tunnel " + std::to_string(k) : o.name;
  t.centre = centroid(o, t.area);
  for (int h = 0; h < 12; ++h) t.sectors[static_cast<std::size_t>(h)].hour = h == 0 ? 12 : h;
  std::vector<std::uint32_t> sources;
  for (std::uint32_t n = 0; n < nodes; ++n)
    if (g.opening[n] == k) {
      sources.push_back(n);
      if (f.p.state(g.particle[n]) == ParticleState::Excavated) t.excavated = true;
    }
  std::vector<int> best(nodes, kUnreached);
  search(g, sources, hops, best);
  AxisSums axis;
  for (std::uint32_t n = 0; n < nodes; ++n) {
    if (g.kind[n] != Node::Failed || best[n] == kUnreached) continue;
    connected[n] = 1;
    add_to_zone(f, g.particle[n], o, stress, t, axis);
  }
  if (axis.wsum > 0.0) {
    t.axis_deg = wrap180(0.5 * std::atan2(axis.s2, axis.c2) * kDeg);
    t.axis_to_sigma1_deg = axis_angle(t.axis_deg, stress.sigma1_deg);
    t.axis_concentration = std::hypot(axis.c2, axis.s2) / axis.wsum;
  }
  return t;
}

// Tunnel t's damaged zone (DamagedZone) over the graph of the damaged particles `g`.
void damaged_zone(const Frame& f, const Graph& g, const Outline& o, int hops, TunnelDamage& t) {
  const std::size_t nodes = g.particle.size();
  std::vector<std::uint32_t> sources;
  for (std::uint32_t n = 0; n < nodes; ++n)
    if (g.opening[n] == t.index) sources.push_back(n);
  std::vector<int> best(nodes, kUnreached);
  search(g, sources, hops, best);
  DamagedZone& z = t.damaged;
  for (std::uint32_t n = 0; n < nodes; ++n) {
    if (g.kind[n] != Node::Failed || best[n] == kUnreached) continue;
    const std::size_t i = g.particle[n];
    const Vec2 pos = f.position(i);
    const double clock = clock_angle_deg({pos.x - t.centre.x, pos.y - t.centre.y});
    const int hour = clock_hour(clock);
    const double centre = distance_to_outline(o, pos), depth = centre + half_cell(f.volume[i]);
    double& sector = z.depth[static_cast<std::size_t>(hour % 12)];
    sector = std::max(sector, depth);
    if (depth > z.max_depth) z.max_depth = depth, z.hour = hour, z.clock_deg = clock;
    z.max_centre_depth = std::max(z.max_centre_depth, centre);
    const bool failed = is_failed(f.p.state(i));
    z.area += f.volume[i];
    z.weighted_area += (failed ? 1.0 : f.damage[i]) * f.volume[i];
    if (failed) z.failed_area += f.volume[i];
  }
}

// A cluster of the given particles: counts, centroid, bounds, extent, the nearest fissure
// within `reach` and the distance to the nearest wall.
Cluster make_cluster(const Frame& f, const std::vector<std::size_t>& members,
                     const GeometrySet& geometry, double reach) {
  const auto& xs = f.xs;
  const auto& ys = f.ys;
  Cluster c;
  c.bounds = {{xs[members[0]], ys[members[0]]}, {xs[members[0]], ys[members[0]]}};
  double sx = 0.0, sy = 0.0;
  double nearest = std::numeric_limits<double>::infinity();
  for (const std::size_t i : members) {
    ++(f.is_shear(i) ? c.shear : c.tensile);
    sx += xs[i];
    sy += ys[i];
    c.bounds.min = {std::min(c.bounds.min.x, xs[i]), std::min(c.bounds.min.y, ys[i])};
    c.bounds.max = {std::max(c.bounds.max.x, xs[i]), std::max(c.bounds.max.y, ys[i])};
    for (std::size_t k = 0; k < geometry.fissures.size(); ++k) {
      const double d = std::sqrt(geometry::squared_distance({xs[i], ys[i]}, geometry.fissures[k]));
      if (d < nearest) {
        nearest = d;
        if (d <= reach) c.fissure = static_cast<int>(k);
      }
    }
  }
  if (c.fissure >= 0) c.fissure_distance = nearest;
  c.wall_distance = std::numeric_limits<double>::infinity();
  for (const std::size_t i : members)
    for (const auto& o : geometry.tunnels)
      c.wall_distance = std::min(c.wall_distance, distance_to_outline(o, {xs[i], ys[i]}));
  const double count = static_cast<double>(members.size());
  c.centroid = {sx / count, sy / count};
  if (members.size() <= 3000) {
    double e2 = 0.0;
    for (std::size_t a = 0; a < members.size(); ++a)
      for (std::size_t b = a + 1; b < members.size(); ++b)
        e2 = std::max(e2, std::pow(xs[members[a]] - xs[members[b]], 2) +
                              std::pow(ys[members[a]] - ys[members[b]], 2));
    c.extent = std::sqrt(e2);
  } else {
    c.extent = std::hypot(c.bounds.width(), c.bounds.height());
  }
  return c;
}

// The rest of the damage: clusters, each assigned to the nearest fissure within reach (a
// particle that would link to the fissure's band of marked particles); largest first.
void add_clusters(const Frame& f, const Graph& g, const GeometrySet& geometry, double reach,
                  int hops, const std::vector<char>& connected, Report& r) {
  const std::size_t nodes = g.particle.size();
  std::vector<int> assigned(nodes, kUnreached);
  for (std::uint32_t n = 0; n < nodes; ++n) {
    if (g.kind[n] != Node::Failed || connected[n] || assigned[n] != kUnreached) continue;
    search(g, {n}, hops, assigned);
    std::vector<std::size_t> members;
    for (std::uint32_t m = n; m < nodes; ++m)
      if (g.kind[m] == Node::Failed && assigned[m] != kUnreached && assigned[m] >= 0) {
        members.push_back(g.particle[m]);
        assigned[m] = -1;  // taken; -1 < any run, so later searches never re-enter it
      }
    // Fissure nodes touched by this search may be entered again by the next cluster's.
    for (std::uint32_t m = 0; m < nodes; ++m)
      if (g.kind[m] == Node::Fissure) assigned[m] = kUnreached;
    const Cluster c = make_cluster(f, members, geometry, reach);
    (c.fissure >= 0 ? r.near_fissures : r.isolated) += c.size();
    r.clusters.push_back(c);
  }
  std::stable_sort(r.clusters.begin(), r.clusters.end(),
                   [](const Cluster& a, const Cluster& b) { return a.size() > b.size(); });
}

// Consistency remarks: the final frame, history.csv and summary.json should agree.
void add_notes(Report& r) {
  const auto frame_tensile = static_cast<long>(r.states[1]);
  const auto frame_shear = static_cast<long>(r.states[2]);
  if (frame_tensile != r.tensile || frame_shear != r.shear)
    r.notes.push_back("the final frame holds " + std::to_string(frame_tensile) + " tensile and " +
                      std::to_string(frame_shear) + " shear failed particles, summary.json " +
                      std::to_string(r.tensile) + " and " + std::to_string(r.shear));
  if (!r.history.empty() &&
      (r.history.back().tensile != r.tensile || r.history.back().shear != r.shear))
    r.notes.push_back("the last row of history.csv (step " + std::to_string(r.history.back().step) +
                      ") differs from summary.json's failure counts");
  for (const auto& t : r.tunnels)
    if (!t.excavated)
      r.notes.push_back(t.name + " is not excavated in the final frame: depths are measured " +
                        "from its outline all the same");
}

}  // namespace

Report analyse_run(const fs::path& run_dir, const Options& options) {
  check_run_folder(run_dir, options);
  Report r;
  r.run_dir = run_dir;
  r.fissure_hops = options.fissure_hops;

  // Inputs, all read and checked before any analysis.
  const Scene scene = load_scene(run_dir / "scene.json");
  r.spacing = scene.discretisation.spacing;
  r.link_distance = options.link_factor * r.spacing;
  r.stress = stress_directions(scene.in_situ);
  const GeometrySet geometry = read_outlines(run_dir);
  const int outlines = static_cast<int>(geometry.tunnels.size());
  RunStats frame_stats;
  const Particles p = read_final_frame(run_dir, frame_stats);
  r.history = read_history(run_dir / "history.csv");
  r.stats = read_summary(run_dir / "summary.json", r.tensile, r.shear, r.total);
  r.stats.frame = frame_stats.frame;
  r.stats.frames = frame_stats.frames;
  r.stats.final_time = frame_stats.final_time;
  if (!r.stats.stages.empty()) r.wall_convergence_m = r.stats.stages.back().wall_convergence_m;
  check_tunnel_indices(p, outlines, run_dir / r.stats.frame);

  const Frame f(p);
  const std::vector<int> inside = openings(f, geometry, r);
  measure_areas(f, inside, r);
  if (!r.history.empty()) r.fracture_energy_j_per_m = r.history.back().fracture_energy;
  const Graph g = damage_graph(f, inside, r.link_distance,
                               [&](std::size_t i) { return is_failed(p.state(i)); });
  const Graph damaged =
      damage_graph(f, inside, r.link_distance, [&](std::size_t i) { return f.is_damaged(i); });
  std::vector<char> connected(g.particle.size(), 0);
  for (int k = 0; k < outlines; ++k) {
    const Outline& o = geometry.tunnels[static_cast<std::size_t>(k)];
    r.tunnels.push_back(tunnel_damage(f, g, o, k, options.fissure_hops, r.stress, connected));
    damaged_zone(f, damaged, o, options.fissure_hops, r.tunnels.back());
  }
  for (const char c : connected) r.wall_connected += c != 0 ? 1u : 0u;
  add_clusters(f, g, geometry, r.link_distance + scene.fissures.mark_distance, options.fissure_hops,
               connected, r);
  add_notes(r);
  return r;
}

}  // namespace ikspes::report
