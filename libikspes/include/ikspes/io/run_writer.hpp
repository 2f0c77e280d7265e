// The run folder's time series: frames/*.vtu, result.pvd (rewritten atomically after every
// frame, so it always lists complete frames and a run can be watched while it goes),
// frames.csv (every frame with its step, time and stage) and history.csv (one complete line
// per row, flushed).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ikspes/checkpoint.hpp"
#include "ikspes/particles.hpp"
#include "ikspes/solver.hpp"

namespace ikspes::io {

class RunWriter {
 public:
  // Creates dir/frames; starts a new result.pvd and history.csv (a previous run's are replaced).
  // `fields`: the point arrays of each frame (empty = every output field).
  // `regions`: the scene's boundary names; history.csv gets <name>_fx, _fy (reaction, N/m) and
  // _ux, _uy (mean displacement, m) for each.
  RunWriter(std::filesystem::path dir, std::vector<Field> fields,
            std::vector<std::string> regions = {});
  // Continues a run folder from a checkpoint: history.csv is cut back to its first
  // `history_rows` rows, frames written after the checkpoint are deleted, result.pvd and
  // frames.csv list the checkpoint's frames. InputError if the folder holds less than that.
  RunWriter(std::filesystem::path dir, std::vector<Field> fields, std::vector<std::string> regions,
            std::uint64_t history_rows, const std::vector<FrameRecord>& frames);
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  // Writes frames/frame_NNNNNN.vtu (derived fields computed first) and lists it in result.pvd.
  // A frame at the same step as the previous one (a stage boundary) replaces it in the PVD;
  // its file stays in frames/.
  void frame(Particles& particles, long step, double time, const std::string& stage);
  void history(const HistoryRow& row);

  struct Frame {
    std::filesystem::path file;  // relative to the run folder
    long step;
    double time;
    std::string stage;
  };
  const std::vector<Frame>& frames() const { return frames_; }
  // For checkpoints: history rows written, every frame written.
  std::uint64_t history_rows() const { return history_rows_; }
  std::vector<FrameRecord> records() const;

 private:
  void write_pvd() const;
  void write_index() const;
  void list(const Frame& f);

  std::filesystem::path dir_;
  std::vector<Field> fields_;
  std::vector<std::string> regions_;
  std::vector<Frame> frames_;  // those listed in result.pvd
  std::vector<Frame> all_;     // every frame written (frames.csv)
  std::FILE* history_ = nullptr;
  int count_ = 0;
  std::uint64_t history_rows_ = 0;
};

}  // namespace ikspes::io
