// Checkpoints: the whole state of a run, so that `--resume` continues it bit for bit
// (docs/FILES.md "checkpoint.bin"). A versioned little-endian binary file with a checksum,
// written atomically (the previous checkpoint stays in place until the new one is complete).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ikspes/particles.hpp"
#include "ikspes/scene.hpp"
#include "ikspes/solver.hpp"

namespace ikspes {

inline constexpr std::uint32_t kCheckpointFormat = 2;

// The solver's state between two steps (Solver::snapshot, Solver::restore).
struct SolverSnapshot {
  Particles particles;  // every stored field (derived fields are recomputed for output)
  // Accelerations of the last step (the next half kick uses them), the loose-fragment flags
  // of the last rates pass (the next kick reads them), and the particles whose stress the
  // excavation ramp prescribes.
  std::vector<double> ax, ay;
  std::vector<std::uint8_t> isolated, prescribed;
  // The kernel correction matrix of the last rates pass (cache_stress_terms reads it and a
  // particle that stopped being integrated keeps its last one); empty when the correction is off.
  std::vector<double> bxx, bxy, byx, byy;
  // solver.formulation "total_lagrangian": the initial positions (empty otherwise).
  std::vector<double> reference_x, reference_y;
  // Positions the Verlet list was last built at: rebuilt from them, the list and its next
  // rebuild are those of the uninterrupted run.
  std::vector<double> neighbour_x, neighbour_y;
  long step = 0;
  double time = 0.0, dt = 0.0, fixed_dt = 0.0;
  std::uint64_t tensile = 0, shear = 0;
  // Gradual excavation ramp.
  std::vector<std::uint32_t> ramp;
  std::vector<double> ramp_sxx, ramp_syy, ramp_szz, ramp_sxy;
  double ramp_ps = 0.0;
  long ramp_steps = 0, ramp_done = 0;
  std::vector<std::uint8_t> opened;  // per tunnel
  // Wall of the tunnels opened last (convergence reference frame).
  std::vector<std::uint32_t> wall;
  std::vector<double> wall_nx, wall_ny, wall_x0, wall_y0;
  double wall_p0 = 0.0;
  // Where the run is: stage index, steps done in it (in_stage: its set-up is done), the
  // balance stage's count of quiet steps, the stage's result so far, the finished stages.
  std::uint64_t stage_index = 0;
  long stage_step = 0;
  bool in_stage = false;
  int quiet = 0;
  StageResult partial;
  std::vector<StageResult> done;
};

// A frame the run folder lists (io::RunWriter).
struct FrameRecord {
  std::string file;  // relative to the run folder
  long step = 0;
  double time = 0.0;
  std::string stage;
};

struct Checkpoint {
  std::string version;           // ikspes version that wrote it
  std::uint64_t scene_hash = 0;  // scene_hash() of the scene it was written for
  SolverSnapshot solver;
  // What the run folder held when it was written: history.csv rows and every frame written.
  std::uint64_t history_rows = 0;
  std::vector<FrameRecord> frames;
};

// FNV-1a 64 of the resolved scene without the keys that do not change the results
// (solver.threads, output.checkpoint_every).
std::uint64_t scene_hash(const Scene& scene);
// FNV-1a 64.
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h = 0xcbf29ce484222325ULL);

// The ikspes version compiled in.
std::string ikspes_version();

// Writes the checkpoint atomically (temporary file, fsync, rename). InputError naming the file
// when it cannot be written (disk full, unwritable folder).
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& ck);
// Reads and validates a checkpoint for `scene`: InputError naming the file and what differs
// for a missing, truncated or corrupt file (checksum), another format or ikspes version, or
// another scene.
Checkpoint read_checkpoint(const std::filesystem::path& file, const Scene& scene);

}  // namespace ikspes
