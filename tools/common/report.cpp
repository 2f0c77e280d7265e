#include "report.hpp"

#include "python.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "ikspes/atomic_file.hpp"
#include "ikspes/error.hpp"
#include "ikspes/geometry/fissures.hpp"
#include "ikspes/geometry/outline.hpp"
#include "ikspes/io/vtk_files.hpp"
#include "ikspes/neighbours.hpp"
#include "ikspes/particles.hpp"
#include "ikspes/scene.hpp"

namespace ikspes::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

// ---------------------------------------------------------------------------------------------
// Reading the run folder

struct PvdEntry {
  double time = 0.0;
  std::string file;
};

// The DataSet entries of a PVD written by the project (or by ParaView): attributes in any order.
std::vector<PvdEntry> read_pvd(const fs::path& file) {
  const std::string text = read_text_file(file);
  if (text.find("<VTKFile") == std::string::npos || text.find("Collection") == std::string::npos)
    throw InputError(file.string() + ": not a VTK collection (PVD) file");
  std::vector<PvdEntry> out;
  auto attribute = [&](const std::string& element, const std::string& name) -> std::string {
    const std::string key = " " + name + "=\"";
    const auto a = element.find(key);
    if (a == std::string::npos) return {};
    const auto b = element.find('"', a + key.size());
    if (b == std::string::npos) return {};
    return element.substr(a + key.size(), b - a - key.size());
  };
  for (std::size_t pos = text.find("<DataSet"); pos != std::string::npos;
       pos = text.find("<DataSet", pos + 1)) {
    const auto end = text.find('>', pos);
    if (end == std::string::npos) throw InputError(file.string() + ": truncated DataSet element");
    const std::string element = " " + text.substr(pos, end - pos);
    PvdEntry e;
    e.file = attribute(element, "file");
    if (e.file.empty())
      throw InputError(file.string() + ": DataSet entry " + std::to_string(out.size()) +
                       " has no file attribute");
    const std::string t = attribute(element, "timestep");
    char* stop = nullptr;
    e.time = t.empty() ? 0.0 : std::strtod(t.c_str(), &stop);
    if (!t.empty() && (stop == t.c_str() || *stop != '\0' || !std::isfinite(e.time)))
      throw InputError(file.string() + ": DataSet '" + e.file + "' has a bad timestep '" + t + "'");
    out.push_back(e);
  }
  if (out.empty()) throw InputError(file.string() + ": lists no frames (no DataSet entry)");
  return out;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::vector<HistoryPoint> read_history(const fs::path& file,
                                       const std::vector<std::string>& extra) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw InputError(file.string() + ": empty (no header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = split_csv(line);
  auto column = [&](const std::string& name, bool required) -> int {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return static_cast<int>(k);
    if (required)
      throw InputError(file.string() + ": header has no column '" + name + "' (expected " +
                       "step,time,dt,...,tensile,shear,total,stage,...)");
    return -1;
  };
  const int c_step = column("step", true), c_tensile = column("tensile", true),
            c_shear = column("shear", true), c_total = column("total", true),
            c_time = column("time", false), c_stage = column("stage", false),
            c_conv = column("convergence", false);
  std::vector<int> c_extra;
  for (const auto& name : extra) c_extra.push_back(column(name, true));
  std::vector<HistoryPoint> out;
  long line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    const std::string where = file.string() + ": line " + std::to_string(line_no);
    if (cells.size() != header.size())
      throw InputError(where + ": " + std::to_string(cells.size()) + " columns, expected " +
                       std::to_string(header.size()));
    auto number = [&](int c) {
      const std::string& v = cells[static_cast<std::size_t>(c)];
      char* stop = nullptr;
      const double x = std::strtod(v.c_str(), &stop);
      if (v.empty() || *stop != '\0' || !std::isfinite(x))
        throw InputError(where + ": column '" + header[static_cast<std::size_t>(c)] +
                         "' is not a number: '" + v + "'");
      return x;
    };
    auto integer = [&](int c) {
      const double x = number(c);
      if (x != std::floor(x) || x < 0)
        throw InputError(where + ": column '" + header[static_cast<std::size_t>(c)] +
                         "' is not a count: '" + cells[static_cast<std::size_t>(c)] + "'");
      return static_cast<long>(x);
    };
    HistoryPoint h;
    h.step = integer(c_step);
    h.tensile = integer(c_tensile);
    h.shear = integer(c_shear);
    h.total = integer(c_total);
    if (c_time >= 0) h.time = number(c_time);
    if (c_stage >= 0) h.stage = cells[static_cast<std::size_t>(c_stage)];
    if (c_conv >= 0) h.convergence = number(c_conv);
    for (const int c : c_extra) h.extra.push_back(number(c));
    if (!out.empty() && h.step < out.back().step)
      throw InputError(where + ": step " + std::to_string(h.step) + " after step " +
                       std::to_string(out.back().step));
    out.push_back(h);
  }
  return out;
}

namespace {

// A JSON value by dotted path, with a message naming the file and the key.
const json& at(const json& j, const std::string& path, const std::string& file) {
  const json* cur = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!cur->is_object() || !cur->contains(key))
      throw InputError(file + ": missing '" + path + "'");
    cur = &(*cur)[key];
    if (dot == std::string::npos) return *cur;
    start = dot + 1;
  }
}
double num(const json& j, const std::string& path, const std::string& file) {
  const json& v = at(j, path, file);
  if (!v.is_number()) throw InputError(file + ": '" + path + "' is not a number");
  return v.get<double>();
}
double num_or(const json& j, const std::string& key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

RunStats read_summary(const fs::path& file, long& tensile, long& shear, long& total) {
  const std::string f = file.string();
  json j;
  try {
    j = json::parse(read_text_file(file));
  } catch (const json::parse_error& e) {
    throw InputError(f + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw InputError(f + ": not a JSON object");
  RunStats s;
  s.particles = static_cast<long>(num(j, "particles", f));
  s.steps = static_cast<long>(num(j, "steps", f));
  s.wall_time_s = num(j, "wall_time_s", f);
  s.steps_per_second = num_or(j, "steps_per_second", 0.0);
  s.particle_steps_per_second = num_or(j, "particle_steps_per_second", 0.0);
  s.threads = static_cast<long>(num_or(j, "threads", 0.0));
  if (j.contains("scene") && j["scene"].is_string()) s.scene = j["scene"].get<std::string>();
  tensile = static_cast<long>(num(j, "failures.tensile", f));
  shear = static_cast<long>(num(j, "failures.shear", f));
  total = j["failures"].contains("total") ? static_cast<long>(num(j, "failures.total", f))
                                          : tensile + shear;
  if (j.contains("stages")) {
    if (!j["stages"].is_array()) throw InputError(f + ": 'stages' is not an array");
    for (std::size_t k = 0; k < j["stages"].size(); ++k) {
      const json& st = j["stages"][k];
      const std::string key = "stages." + std::to_string(k);
      if (!st.is_object()) throw InputError(f + ": '" + key + "' is not an object");
      StageStats g;
      g.name = st.value("name", std::string());
      g.kind = st.value("kind", std::string());
      g.first_step = static_cast<long>(num_or(st, "first_step", 0.0));
      g.steps = static_cast<long>(num_or(st, "steps", 0.0));
      g.stopped_early = st.contains("stopped_early") && st["stopped_early"].is_boolean() &&
                        st["stopped_early"].get<bool>();
      g.excavated_particles = static_cast<long>(num_or(st, "excavated_particles", 0.0));
      if (st.contains("failures")) {
        g.tensile = static_cast<long>(num_or(st["failures"], "tensile", 0.0));
        g.shear = static_cast<long>(num_or(st["failures"], "shear", 0.0));
      }
      g.wall_convergence_m = num_or(st, "wall_convergence_m", 0.0);
      g.wall_time_s = num_or(st, "wall_time_s", 0.0);
      s.stages.push_back(g);
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers

double distance_to_outline(const Outline& o, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = o.vertices.size();
  for (std::size_t k = 0; k < n; ++k)
    best = std::min(best, geometry::squared_distance(p, {o.vertices[k], o.vertices[(k + 1) % n]}));
  return std::sqrt(best);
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

// ---------------------------------------------------------------------------------------------
// Formatting

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string mpa(double pa) {
  return fmt("%.2f", pa * 1e-6);
}
std::string metres(double m) {
  return fmt("%.2f", m);
}
std::string deg(double d) {
  return fmt("%.1f", d);
}
std::string hour_name(int h) {
  return std::to_string(h) + " o'clock";
}

}  // namespace

double clock_angle_deg(Vec2 d) {
  return wrap360(std::atan2(d.x, d.y) * kDeg);
}

int clock_hour(double clock_deg) {
  const int h = static_cast<int>(std::floor(wrap360(clock_deg + 15.0) / 30.0)) % 12;
  return h == 0 ? 12 : h;
}

// ---------------------------------------------------------------------------------------------

Report analyse_run(const fs::path& run_dir, const Options& options) {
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

  Report r;
  r.run_dir = run_dir;
  r.fissure_hops = options.fissure_hops;

  // Inputs, all read and checked before any analysis.
  const Scene scene = load_scene(run_dir / "scene.json");
  r.spacing = scene.discretisation.spacing;
  r.link_distance = options.link_factor * r.spacing;
  r.stress = stress_directions(scene.in_situ);

  const GeometrySet geometry = io::read_geometry_vtp(run_dir / "geometry.vtp");
  if (geometry.tunnels.empty())
    throw InputError((run_dir / "geometry.vtp").string() + ": holds no tunnel outline");
  for (std::size_t k = 0; k < geometry.tunnels.size(); ++k)
    if (geometry.tunnels[k].vertices.size() < 3)
      throw InputError((run_dir / "geometry.vtp").string() + ": tunnel outline " +
                       std::to_string(k) + " has fewer than 3 vertices");

  const auto pvd = read_pvd(run_dir / "result.pvd");
  const fs::path frame_rel = pvd.back().file;
  const fs::path frame = run_dir / frame_rel;
  if (!fs::is_regular_file(frame))
    throw InputError((run_dir / "result.pvd").string() + ": lists " + frame_rel.string() +
                     ", which does not exist");
  const Particles p = io::read_particles_vtu(frame);

  r.history = read_history(run_dir / "history.csv");
  r.stats = read_summary(run_dir / "summary.json", r.tensile, r.shear, r.total);
  r.stats.frame = frame_rel;
  r.stats.frames = pvd.size();
  r.stats.final_time = pvd.back().time;
  if (!r.stats.stages.empty()) r.wall_convergence_m = r.stats.stages.back().wall_convergence_m;

  const auto xs = p.real(Field::Position, 0);
  const auto ys = p.real(Field::Position, 1);
  const auto tunnel = p.int32(Field::Tunnel);
  const int outlines = static_cast<int>(geometry.tunnels.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    if (tunnel[i] < -1 || tunnel[i] >= outlines)
      throw InputError(frame.string() + ": array 'tunnel' holds " + std::to_string(tunnel[i]) +
                       " at index " + std::to_string(i) + ", but geometry.vtp has " +
                       std::to_string(outlines) + " tunnel outline(s)");

  // Which opening holds each particle: the `tunnel` array, or the outline (a failed particle
  // the array says is outside but lies within an outline still went with the excavation).
  std::vector<int> inside(p.size(), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ++r.states[static_cast<std::size_t>(p.state(i))];
    inside[i] = tunnel[i];
    if (inside[i] < 0 && is_failed(p.state(i)))
      for (int k = 0; k < outlines; ++k)
        if (geometry::contains(geometry.tunnels[static_cast<std::size_t>(k)], {xs[i], ys[i]})) {
          inside[i] = k;
          break;
        }
  }

  // The damage graph.
  Graph g;
  std::vector<double> gx, gy;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParticleState s = p.state(i);
    Node kind;
    if (inside[i] >= 0) {
      kind = Node::Opening;
      if (is_failed(s)) ++r.failed_inside;
    } else if (is_failed(s)) {
      kind = Node::Failed;
    } else if (s == ParticleState::Fissure) {
      kind = Node::Fissure;
    } else {
      continue;
    }
    g.particle.push_back(i);
    g.kind.push_back(kind);
    g.opening.push_back(kind == Node::Opening ? inside[i] : -1);
    gx.push_back(xs[i]);
    gy.push_back(ys[i]);
  }
  g.links = find_neighbours(gx, gy, r.link_distance);
  const std::size_t nodes = g.particle.size();
  const auto mode = p.uint8(Field::FailureMode);
  auto is_shear = [&](std::size_t i) {
    return p.state(i) == ParticleState::ShearFailed ||
           (p.state(i) != ParticleState::TensileFailed &&
            mode[i] == static_cast<std::uint8_t>(FailureMode::Shear));
  };

  // Damage connected to each tunnel's wall: chains starting at its opening.
  std::vector<char> connected(nodes, 0);
  for (int k = 0; k < outlines; ++k) {
    const Outline& o = geometry.tunnels[static_cast<std::size_t>(k)];
    TunnelDamage t;
    t.index = k;
    t.name = o.name.empty() ? "tunnel " + std::to_string(k) : o.name;
    t.centre = centroid(o, t.area);
    for (int h = 0; h < 12; ++h) t.sectors[static_cast<std::size_t>(h)].hour = h == 0 ? 12 : h;
    std::vector<std::uint32_t> sources;
    for (std::uint32_t n = 0; n < nodes; ++n)
      if (g.opening[n] == k) {
        sources.push_back(n);
        if (p.state(g.particle[n]) == ParticleState::Excavated) t.excavated = true;
      }
    std::vector<int> best(nodes, kUnreached);
    search(g, sources, options.fissure_hops, best);
    double c2 = 0.0, s2 = 0.0, wsum = 0.0;
    for (std::uint32_t n = 0; n < nodes; ++n) {
      if (g.kind[n] != Node::Failed || best[n] == kUnreached) continue;
      connected[n] = 1;
      const std::size_t i = g.particle[n];
      const Vec2 pos{xs[i], ys[i]};
      const Vec2 d{pos.x - t.centre.x, pos.y - t.centre.y};
      const double clock = clock_angle_deg(d);
      const int hour = clock_hour(clock);
      const double depth = distance_to_outline(o, pos);
      Sector& sec = t.sectors[static_cast<std::size_t>(hour % 12)];
      sec.depth = std::max(sec.depth, depth);
      const bool shear = is_shear(i);
      ++(shear ? sec.shear : sec.tensile);
      ++(shear ? t.shear : t.tensile);
      const double angle = wrap360(90.0 - clock);
      c2 += depth * std::cos(2.0 * angle / kDeg);
      s2 += depth * std::sin(2.0 * angle / kDeg);
      wsum += depth;
      if (!t.deepest.any || depth > t.deepest.depth) {
        t.deepest.any = true;
        t.deepest.depth = depth;
        t.deepest.position = pos;
        t.deepest.hour = hour;
        t.deepest.clock_deg = clock;
        t.deepest.angle_deg = angle;
        t.deepest.to_sigma1_deg = axis_angle(angle, r.stress.sigma1_deg);
        t.deepest.to_sigma3_deg = axis_angle(angle, r.stress.sigma3_deg);
        t.deepest.mode = shear ? "shear" : "tensile";
      }
    }
    if (wsum > 0.0) {
      t.axis_deg = wrap180(0.5 * std::atan2(s2, c2) * kDeg);
      t.axis_to_sigma1_deg = axis_angle(t.axis_deg, r.stress.sigma1_deg);
      t.axis_concentration = std::hypot(c2, s2) / wsum;
    }
    r.tunnels.push_back(t);
  }
  for (std::uint32_t n = 0; n < nodes; ++n) r.wall_connected += connected[n] != 0 ? 1u : 0u;

  // The rest of the damage: clusters, each assigned to the nearest fissure within reach (a
  // particle that would link to the fissure's band of marked particles).
  const double reach = r.link_distance + scene.fissures.mark_distance;
  std::vector<int> assigned(nodes, kUnreached);
  for (std::uint32_t n = 0; n < nodes; ++n) {
    if (g.kind[n] != Node::Failed || connected[n] || assigned[n] != kUnreached) continue;
    search(g, {n}, options.fissure_hops, assigned);
    std::vector<std::size_t> members;
    for (std::uint32_t m = n; m < nodes; ++m)
      if (g.kind[m] == Node::Failed && assigned[m] != kUnreached && assigned[m] >= 0) {
        members.push_back(g.particle[m]);
        assigned[m] = -1;  // taken; -1 < any run, so later searches never re-enter it
      }
    // Fissure nodes touched by this search may be entered again by the next cluster's.
    for (std::uint32_t m = 0; m < nodes; ++m)
      if (g.kind[m] == Node::Fissure) assigned[m] = kUnreached;
    Cluster c;
    c.bounds = {{xs[members[0]], ys[members[0]]}, {xs[members[0]], ys[members[0]]}};
    double sx = 0.0, sy = 0.0;
    double nearest = std::numeric_limits<double>::infinity();
    for (const std::size_t i : members) {
      ++(is_shear(i) ? c.shear : c.tensile);
      sx += xs[i];
      sy += ys[i];
      c.bounds.min = {std::min(c.bounds.min.x, xs[i]), std::min(c.bounds.min.y, ys[i])};
      c.bounds.max = {std::max(c.bounds.max.x, xs[i]), std::max(c.bounds.max.y, ys[i])};
      for (std::size_t f = 0; f < geometry.fissures.size(); ++f) {
        const double d =
            std::sqrt(geometry::squared_distance({xs[i], ys[i]}, geometry.fissures[f]));
        if (d < nearest) {
          nearest = d;
          if (d <= reach) c.fissure = static_cast<int>(f);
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
    (c.fissure >= 0 ? r.near_fissures : r.isolated) += c.size();
    r.clusters.push_back(c);
  }
  std::stable_sort(r.clusters.begin(), r.clusters.end(),
                   [](const Cluster& a, const Cluster& b) { return a.size() > b.size(); });

  // Consistency remarks.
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
  return r;
}

// ---------------------------------------------------------------------------------------------
// Markdown

namespace {

// At most about `rows` rows of the history: evenly spaced, plus every stage's last row and the
// final row.
std::vector<std::size_t> history_rows(const std::vector<HistoryPoint>& h, std::size_t rows) {
  std::vector<std::size_t> out;
  if (h.empty()) return out;
  const std::size_t stride = std::max<std::size_t>(1, (h.size() + rows - 1) / rows);
  for (std::size_t k = 0; k < h.size(); ++k) {
    const bool stage_end = k + 1 == h.size() || h[k + 1].stage != h[k].stage;
    if (k % stride == stride - 1 || stage_end || k == 0) out.push_back(k);
  }
  return out;
}

}  // namespace

std::string to_markdown(const Report& r) {
  std::ostringstream m;
  const std::string run_name = fs::absolute(r.run_dir).lexically_normal().filename().string();
  m << "# Run report: " << (run_name.empty() ? r.run_dir.string() : run_name) << "\n\n";
  m << "Run folder `" << r.run_dir.string() << "`, scene `"
    << (r.stats.scene.empty() ? std::string("scene.json") : r.stats.scene) << "`. Final frame `"
    << r.stats.frame.generic_string() << "` (t = " << fmt("%.6g", r.stats.final_time)
    << " s, the last of " << r.stats.frames << " in result.pvd). Definitions: docs/REPORT.md.\n\n";
  for (const auto& n : r.notes) m << "> Note: " << n << ".\n\n";

  m << "## Failures at the end\n\n| mode | particles |\n|---|---:|\n"
    << "| tensile | " << r.tensile << " |\n| shear | " << r.shear << " |\n| total | " << r.total
    << " |\n\n";
  m << "| where (final frame) | failed particles |\n|---|---:|\n"
    << "| connected to a tunnel wall (damage zone) | " << r.wall_connected << " |\n"
    << "| around pre-existing fissures, not connected to a wall | " << r.near_fissures << " |\n"
    << "| isolated, away from walls and fissures | " << r.isolated << " |\n"
    << "| inside an opening (excavated with it) | " << r.failed_inside << " |\n\n"
    << "Pre-existing fissure particles (not damage): " << r.states[3] << ".\n\n";

  m << "## Failures against the step\n\n";
  if (std::find(r.plots.begin(), r.plots.end(), "failures.png") != r.plots.end())
    m << "![failures against the step](failures.png)\n\n";
  m << "| step | time (s) | stage | tensile | shear | total |\n|---:|---:|---|---:|---:|---:|\n";
  for (const std::size_t k : history_rows(r.history, 20)) {
    const auto& h = r.history[k];
    m << "| " << h.step << " | " << fmt("%.4g", h.time) << " | " << h.stage << " | " << h.tensile
      << " | " << h.shear << " | " << h.total << " |\n";
  }
  m << "\n(" << r.history.size() << " rows in history.csv; all of them in report.json.)\n\n";

  m << "## Damage zone depth by clock direction\n\n"
    << "Depth from the tunnel outline of the failed particles connected to the wall through "
    << "failed particles closer than " << metres(r.link_distance) << " m ("
    << fmt("%.3g", r.link_distance / r.spacing) << " dx), crossing at "
    << "most " << r.fissure_hops << " consecutive fissure particles. 12 o'clock is +y (up), "
    << "3 o'clock +x; each sector spans 30 degrees centred on its hour.\n\n";
  if (std::find(r.plots.begin(), r.plots.end(), "damage_rose.png") != r.plots.end())
    m << "![damage depth per clock sector](damage_rose.png)\n\n";
  for (const auto& t : r.tunnels) {
    m << "### " << t.name << "\n\n"
      << "Centre (" << metres(t.centre.x) << ", " << metres(t.centre.y) << ") m, area "
      << metres(t.area) << " m², " << (t.excavated ? "excavated" : "not excavated") << "; "
      << (t.tensile + t.shear) << " damaged particles (" << t.tensile << " tensile, " << t.shear
      << " shear).\n\n"
      << "| sector | depth (m) | tensile | shear |\n|---|---:|---:|---:|\n";
    for (const auto& s : t.sectors)
      m << "| " << hour_name(s.hour) << " | " << metres(s.depth) << " | " << s.tensile << " | "
        << s.shear << " |\n";
    m << "\n";
    if (t.deepest.any) {
      m << "Deepest damage: " << metres(t.deepest.depth) << " m at " << hour_name(t.deepest.hour)
        << " (clock " << deg(t.deepest.clock_deg) << "°, " << deg(t.deepest.angle_deg)
        << "° from +x), a " << t.deepest.mode << " failure at (" << metres(t.deepest.position.x)
        << ", " << metres(t.deepest.position.y) << "); " << deg(t.deepest.to_sigma1_deg)
        << "° from the σ1 axis, " << deg(t.deepest.to_sigma3_deg) << "° from the σ3 axis.\n\n"
        << "Damage axis (depth-weighted axial mean): " << deg(t.axis_deg) << "° from +x, "
        << deg(t.axis_to_sigma1_deg) << "° from the σ1 axis (concentration "
        << fmt("%.2f", t.axis_concentration) << ").\n\n";
    } else {
      m << "No damage connected to this wall.\n\n";
    }
  }

  const auto& s = r.stress;
  m << "## Damage against the in-situ principal stresses\n\n"
    << "In-situ stress (compression positive): σxx = " << mpa(s.sxx) << ", σyy = " << mpa(s.syy)
    << ", τxy = " << mpa(s.sxy) << " MPa.\n\n"
    << "| | MPa | axis (° from +x) | clock sectors |\n|---|---:|---:|---|\n"
    << "| σ1 (most compressive) | " << mpa(s.sigma1) << " | " << deg(s.sigma1_deg) << " | "
    << s.sigma1_hours[0] << " and " << s.sigma1_hours[1] << " o'clock |\n"
    << "| σ3 (least compressive) | " << mpa(s.sigma3) << " | " << deg(s.sigma3_deg) << " | "
    << s.hoop_peak_hours[0] << " and " << s.hoop_peak_hours[1] << " o'clock |\n\n"
    << "Kirsch, circular opening: the wall's hoop stress peaks at " << mpa(s.hoop_max)
    << " MPa (3σ1 − σ3) on the σ3 axis, perpendicular to σ1 (" << s.hoop_peak_hours[0] << " and "
    << s.hoop_peak_hours[1] << " o'clock), where shear damage is expected; it is lowest, "
    << mpa(s.hoop_min) << " MPa (3σ3 − σ1), on the σ1 axis.\n\n"
    << "| tunnel | deepest (m) | sector | angle from +x (°) | to σ1 axis (°) | to σ3 axis (°) | "
       "damage axis to σ1 (°) |\n|---|---:|---|---:|---:|---:|---:|\n";
  for (const auto& t : r.tunnels) {
    if (!t.deepest.any) {
      m << "| " << t.name << " | 0.00 | | | | | |\n";
      continue;
    }
    m << "| " << t.name << " | " << metres(t.deepest.depth) << " | " << hour_name(t.deepest.hour)
      << " | " << deg(t.deepest.angle_deg) << " | " << deg(t.deepest.to_sigma1_deg) << " | "
      << deg(t.deepest.to_sigma3_deg) << " | " << deg(t.axis_to_sigma1_deg) << " |\n";
  }
  m << "\n";

  m << "## Damage away from the tunnel walls\n\n";
  if (r.clusters.empty()) {
    m << "None: every failed particle outside the openings is connected to a wall.\n\n";
  } else {
    m << r.clusters.size() << " cluster(s): " << r.near_fissures << " particles around fissures, "
      << r.isolated << " isolated.\n\n"
      << "| # | particles | tensile | shear | centroid (m) | extent (m) | near fissure | "
         "distance (m) | to a wall (m) |\n|---:|---:|---:|---:|---|---:|---|---:|---:|\n";
    for (std::size_t k = 0; k < r.clusters.size() && k < 20; ++k) {
      const auto& c = r.clusters[k];
      m << "| " << k + 1 << " | " << c.size() << " | " << c.tensile << " | " << c.shear << " | ("
        << metres(c.centroid.x) << ", " << metres(c.centroid.y) << ") | " << metres(c.extent)
        << " | " << (c.fissure >= 0 ? std::to_string(c.fissure) : std::string("none")) << " | "
        << (c.fissure >= 0 ? metres(c.fissure_distance) : std::string("")) << " | "
        << metres(c.wall_distance) << " |\n";
    }
    if (r.clusters.size() > 20) m << "\n(" << r.clusters.size() - 20 << " more in report.json.)\n";
    m << "\n";
  }

  m << "## Wall convergence\n\nMean inward wall displacement since the excavation began: "
    << fmt("%.4g", r.wall_convergence_m * 1e3) << " mm at the end.\n\n";

  m << "## Run statistics\n\n| | |\n|---|---:|\n"
    << "| particles | " << r.stats.particles << " |\n"
    << "| steps | " << r.stats.steps << " |\n"
    << "| wall time (s) | " << fmt("%.3f", r.stats.wall_time_s) << " |\n"
    << "| steps per second | " << fmt("%.1f", r.stats.steps_per_second) << " |\n"
    << "| particle-steps per second | " << fmt("%.3g", r.stats.particle_steps_per_second) << " |\n"
    << "| threads | " << r.stats.threads << " |\n"
    << "| particle spacing dx (m) | " << fmt("%.4g", r.spacing) << " |\n\n";
  if (!r.stats.stages.empty()) {
    m << "| stage | kind | first step | steps | stopped early | excavated | tensile | shear | "
         "wall convergence (mm) | wall time (s) |\n"
         "|---|---|---:|---:|---|---:|---:|---:|---:|---:|\n";
    for (const auto& g : r.stats.stages)
      m << "| " << g.name << " | " << g.kind << " | " << g.first_step << " | " << g.steps << " | "
        << (g.stopped_early ? "yes" : "no") << " | " << g.excavated_particles << " | " << g.tensile
        << " | " << g.shear << " | " << fmt("%.4g", g.wall_convergence_m * 1e3) << " | "
        << fmt("%.3f", g.wall_time_s) << " |\n";
    m << "\n";
  }
  return m.str();
}

// ---------------------------------------------------------------------------------------------
// JSON

std::string to_json(const Report& r) {
  json j;
  j["run_dir"] = r.run_dir.string();
  j["frame"] = r.stats.frame.generic_string();
  j["final_time_s"] = r.stats.final_time;
  j["definitions"] = {{"spacing_m", r.spacing},
                      {"link_distance_m", r.link_distance},
                      {"fissure_hops", r.fissure_hops},
                      {"depth", "distance from the tunnel outline to the particle centre [m]"},
                      {"clock", "12 o'clock +y, 3 o'clock +x, sectors of 30 deg centred on hours"},
                      {"angles", "deg counter-clockwise from +x; stresses compression positive"}};
  j["failures"] = {{"tensile", r.tensile}, {"shear", r.shear}, {"total", r.total}};
  json states = json::object();
  for (std::size_t k = 0; k < kStateCount; ++k) states[std::string(kStateNames[k])] = r.states[k];
  j["final_states"] = states;
  j["damage"] = {{"wall_connected", r.wall_connected},
                 {"near_fissures", r.near_fissures},
                 {"isolated", r.isolated},
                 {"inside_openings", r.failed_inside}};
  json hist = json::array();
  for (const auto& h : r.history)
    hist.push_back({{"step", h.step},
                    {"time", h.time},
                    {"stage", h.stage},
                    {"tensile", h.tensile},
                    {"shear", h.shear},
                    {"total", h.total},
                    {"convergence_m", h.convergence}});
  j["failures_vs_step"] = hist;
  json tunnels = json::array();
  for (const auto& t : r.tunnels) {
    json sectors = json::array();
    for (const auto& s : t.sectors)
      sectors.push_back({{"hour", s.hour},
                         {"clock_deg", 30.0 * (s.hour % 12)},
                         {"depth_m", s.depth},
                         {"tensile", s.tensile},
                         {"shear", s.shear}});
    json tj = {{"name", t.name},
               {"index", t.index},
               {"centre", {t.centre.x, t.centre.y}},
               {"area_m2", t.area},
               {"excavated", t.excavated},
               {"tensile", t.tensile},
               {"shear", t.shear},
               {"sectors", sectors},
               {"max_depth_m", t.deepest.depth},
               {"axis_deg", t.axis_deg},
               {"axis_to_sigma1_deg", t.axis_to_sigma1_deg},
               {"axis_concentration", t.axis_concentration}};
    if (t.deepest.any)
      tj["deepest"] = {{"depth_m", t.deepest.depth},
                       {"position", {t.deepest.position.x, t.deepest.position.y}},
                       {"hour", t.deepest.hour},
                       {"clock_deg", t.deepest.clock_deg},
                       {"angle_deg", t.deepest.angle_deg},
                       {"to_sigma1_deg", t.deepest.to_sigma1_deg},
                       {"to_sigma3_deg", t.deepest.to_sigma3_deg},
                       {"mode", t.deepest.mode}};
    else
      tj["deepest"] = nullptr;
    tunnels.push_back(tj);
  }
  j["tunnels"] = tunnels;
  const auto& s = r.stress;
  j["in_situ_stress"] = {{"sxx_pa", s.sxx},
                         {"syy_pa", s.syy},
                         {"sxy_pa", s.sxy},
                         {"sigma1_pa", s.sigma1},
                         {"sigma3_pa", s.sigma3},
                         {"sigma1_deg", s.sigma1_deg},
                         {"sigma3_deg", s.sigma3_deg},
                         {"sigma1_hours", s.sigma1_hours},
                         {"kirsch_hoop_max_pa", s.hoop_max},
                         {"kirsch_hoop_min_pa", s.hoop_min},
                         {"kirsch_hoop_peak_hours", s.hoop_peak_hours}};
  json clusters = json::array();
  for (const auto& c : r.clusters)
    clusters.push_back(
        {{"particles", c.size()},
         {"tensile", c.tensile},
         {"shear", c.shear},
         {"centroid", {c.centroid.x, c.centroid.y}},
         {"bounds", {c.bounds.min.x, c.bounds.min.y, c.bounds.max.x, c.bounds.max.y}},
         {"extent_m", c.extent},
         {"fissure", c.fissure >= 0 ? json(c.fissure) : json(nullptr)},
         {"fissure_distance_m", c.fissure >= 0 ? json(c.fissure_distance) : json(nullptr)},
         {"wall_distance_m", c.wall_distance}});
  j["clusters"] = clusters;
  j["wall_convergence_m"] = r.wall_convergence_m;
  json stages = json::array();
  for (const auto& g : r.stats.stages)
    stages.push_back({{"name", g.name},
                      {"kind", g.kind},
                      {"first_step", g.first_step},
                      {"steps", g.steps},
                      {"stopped_early", g.stopped_early},
                      {"excavated_particles", g.excavated_particles},
                      {"tensile", g.tensile},
                      {"shear", g.shear},
                      {"wall_convergence_m", g.wall_convergence_m},
                      {"wall_time_s", g.wall_time_s}});
  j["run"] = {{"scene", r.stats.scene},
              {"particles", r.stats.particles},
              {"steps", r.stats.steps},
              {"wall_time_s", r.stats.wall_time_s},
              {"steps_per_second", r.stats.steps_per_second},
              {"particle_steps_per_second", r.stats.particle_steps_per_second},
              {"threads", r.stats.threads},
              {"frames", r.stats.frames},
              {"stages", stages}};
  j["notes"] = r.notes;
  j["plots"] = r.plots;
  return j.dump(2) + "\n";
}

std::string brief(const Report& r) {
  std::ostringstream b;
  b << "Report: " << r.tensile << " tensile, " << r.shear << " shear failures; " << r.wall_connected
    << " connected to the walls, " << r.near_fissures << " around fissures, " << r.isolated
    << " isolated\n";
  for (const auto& t : r.tunnels) {
    b << "  " << t.name << ": damage depth (m) by clock hour 12..11:";
    for (const auto& s : t.sectors) b << " " << fmt("%.1f", s.depth);
    b << "\n";
    if (t.deepest.any)
      b << "    deepest " << metres(t.deepest.depth) << " m at " << hour_name(t.deepest.hour)
        << ", " << deg(t.deepest.to_sigma1_deg) << " deg from the sigma1 axis\n";
  }
  b << "  wall convergence " << fmt("%.4g", r.wall_convergence_m * 1e3) << " mm\n";
  return b.str();
}

// ---------------------------------------------------------------------------------------------
// Plots

fs::path plot_script() {
  return python::find_script("report_plots.py", "IKSPES_REPORT_PLOTS");
}

std::vector<pipeline::Written> write_report(Report& r, const fs::path& out_dir,
                                            const Options& options) {
  pipeline::check_output_dir(out_dir);
  const std::string python = python::interpreter(options.python);
  bool plots = options.plots != Plots::None;
  fs::path script;
  if (plots) {
    if (!python::have_matplotlib(python)) {
      const std::string why =
          "matplotlib not found by " + python + " (Debian: apt-get install python3-matplotlib)";
      if (options.plots == Plots::Required)
        throw InputError(why + "; pass --no-plots to write the report without plots");
      r.notes.push_back("plots skipped: " + why);
      plots = false;
    } else {
      script = plot_script();
    }
  }
  r.plots.clear();
  if (plots) r.plots = {"failures.png", "damage_rose.png"};
  const std::string md = to_markdown(r);
  const std::string js = to_json(r);

  fs::create_directories(out_dir);
  std::vector<pipeline::Written> written;
  if (plots) {
    // The script reads the report's JSON and writes both PNGs under temporary names; all three
    // are renamed into place only when it succeeded.
    const fs::path json_tmp = temporary_path_for(out_dir / "report.json");
    const fs::path fail_tmp = temporary_path_for(out_dir / "failures.png");
    const fs::path rose_tmp = temporary_path_for(out_dir / "damage_rose.png");
    auto cleanup = [&] {
      std::error_code ec;
      for (const auto& t : {json_tmp, fail_tmp, rose_tmp}) fs::remove(t, ec);
    };
    try {
      {
        std::ofstream o(json_tmp, std::ios::binary);
        o << js;
        if (!o.flush()) throw InputError((out_dir / "report.json").string() + ": write failed");
      }
      const int rc = python::run(
          {python, script.string(), json_tmp.string(), fail_tmp.string(), rose_tmp.string()},
          false);
      if (rc != 0 || !fs::is_regular_file(fail_tmp) || !fs::is_regular_file(rose_tmp))
        throw InputError(script.string() + ": plotting failed (exit code " + std::to_string(rc) +
                         "); pass --no-plots to write the report without plots");
      fs::rename(fail_tmp, out_dir / "failures.png");
      fs::rename(rose_tmp, out_dir / "damage_rose.png");
      fs::rename(json_tmp, out_dir / "report.json");
    } catch (...) {
      cleanup();
      throw;
    }
    written.push_back({out_dir / "failures.png", "tensile, shear and total failures against step"});
    written.push_back(
        {out_dir / "damage_rose.png", "rose diagram of damage depth per clock sector"});
  } else {
    write_text_file(out_dir / "report.json", js);
  }
  write_text_file(out_dir / "report.md", md);
  written.insert(written.begin(), {out_dir / "report.json", "the report's numbers as JSON"});
  written.insert(written.begin(), {out_dir / "report.md", "the run report (Markdown tables)"});
  return written;
}

Report report_run(const fs::path& run_dir, const fs::path& out_dir, const Options& options) {
  Report r = analyse_run(run_dir, options);
  const auto files = write_report(r, out_dir, options);
  std::cout << "\n" << brief(r);
  for (const auto& n : r.notes) std::cout << "  note: " << n << "\n";
  pipeline::print_written(files);
  return r;
}

}  // namespace ikspes::report
