#include "pipeline.hpp"

#include <chrono>
#include <iostream>
#include <sstream>

#include "ikspes/atomic_file.hpp"
#include "ikspes/derived.hpp"
#include "ikspes/error.hpp"
#include "ikspes/geometry/fissures.hpp"
#include "ikspes/geometry/outline.hpp"
#include "ikspes/io/vtk_files.hpp"

namespace ikspes::pipeline {

namespace fs = std::filesystem;

void add_scene_options(cli::Parser& parser) {
  parser.repeated("set", "KEY=VALUE",
                  "override one scene entry by its dotted path, e.g. --set fissures.count=30 "
                  "(VALUE is JSON, or a plain string)");
}

Scene scene_from_args(const cli::Args& args) {
  const auto sets = args.all("set");
  if (args.positional.empty()) return default_scene(sets);
  return load_scene(args.positional.front(), sets);
}

GeometrySet build_geometry(const Scene& scene, const std::optional<fs::path>& geometry_file) {
  GeometrySet g;
  if (geometry_file) {
    g = io::read_geometry_vtp(*geometry_file);
    std::vector<std::string> labels;
    for (std::size_t k = 0; k < g.tunnels.size(); ++k) {
      labels.push_back("tunnel " + std::to_string(k) + " (\"" + g.tunnels[k].name + "\")");
      geometry::validate_outline(g.tunnels[k], scene.domain.box(),
                                 geometry_file->string() + ": " + labels.back());
    }
    if (g.tunnels.empty())
      throw InputError(geometry_file->string() + ": holds no tunnel outline (kind 0 cell)");
    geometry::check_disjoint(g.tunnels, geometry_file->string(), labels);
    return g;
  }
  g.tunnels = geometry::build_outlines(scene);
  g.fissures = geometry::build_fissures(scene);
  return g;
}

Seeded seed(const Scene& scene, const std::optional<fs::path>& geometry_file) {
  Seeded s;
  s.geometry = build_geometry(scene, geometry_file);
  const auto t0 = std::chrono::steady_clock::now();
  s.particles = geometry::seed_particles(scene, s.geometry, &s.counts);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  compute_derived(s.particles);  // sigma1, sigma3, ... of the in-situ state, for ParaView
  return s;
}

void check_output_dir(const fs::path& dir) {
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw InputError(dir.string() + ": exists and is not a directory");
}

std::vector<Written> write_seeded(const fs::path& dir, const Scene& scene, const Seeded& s) {
  check_output_dir(dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the output folder: " + ec.message());
  std::vector<Written> out;
  write_text_file(dir / "scene.json", scene.resolved_json);
  out.push_back({dir / "scene.json", "the scene as run, every default filled in"});
  io::write_geometry_vtp(dir / "geometry.vtp", s.geometry);
  out.push_back({dir / "geometry.vtp", std::to_string(s.geometry.tunnels.size()) +
                                           " tunnel outline(s) and " +
                                           std::to_string(s.geometry.fissures.size()) +
                                           " fissure(s) as polylines (cell array 'kind')"});
  io::write_particles_vtu(dir / "particles.vtu", s.particles);
  out.push_back({dir / "particles.vtu", std::to_string(s.particles.size()) +
                                            " particles: positions, volume, mass, strengths, "
                                            "marks, states, in-situ stress"});
  return out;
}

std::string describe_counts(const Seeded& s) {
  std::ostringstream o;
  o << s.particles.size() << " particles: " << s.counts.interior << " in the model (" << s.counts.nx
    << " x " << s.counts.ny << "), " << s.counts.boundary << " boundary, " << s.counts.tunnel
    << " tunnel, " << s.counts.fissure << " on fissures";
  if (s.counts.wall > 0)
    o << "; " << s.counts.wall << " in wall layers, relaxed: max |sum V grad W| h "
      << s.counts.relax_before << " -> " << s.counts.relax_after;
  return o.str();
}

void print_written(const std::vector<Written>& files) {
  std::cout << "Wrote:\n";
  for (const auto& f : files) std::cout << "  " << f.path.string() << "  " << f.what << "\n";
}

}  // namespace ikspes::pipeline
