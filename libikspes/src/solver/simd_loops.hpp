// The vectorised pair loops (solver.simd "auto", the default; simd_loops.cpp): the rates and
// forces loops of both formulations written with Highway's portable vectors and compiled once
// per instruction set (AVX-512, AVX2, SSE4 and a portable fallback). The set the processor
// supports best is chosen at run time, when the solver is built, so one binary uses AVX-512
// where the processor has it. Their sums are the scalar loops' sums over the same pairs in
// another order (lane by lane, then across the lanes): they differ by round-off, never by which
// pairs count (tests/solver/test_simd.cpp, docs/PERFORMANCE.md).
#pragma once

#include "state.hpp"

namespace ikspes::detail {

struct SimdPhases {
  Solver::State::Phase rates = nullptr;
  Solver::State::Phase forces = nullptr;
  const char* target = "";  // Highway's name of the instruction set, e.g. "AVX3" (AVX-512)
  std::size_t lanes = 1;    // doubles per vector
};

// The updated-Lagrangian loops for a kernel, with or without the viscosity and the kernel
// correction. The energy equation and the artificial stress have no vectorised loops (their
// pair terms stay scalar, docs/PERFORMANCE.md): the caller keeps the scalar loops for them.
SimdPhases simd_updated_lagrangian(KernelKind kernel, bool viscosity, bool correction);
// The total-Lagrangian loops (the pair terms of the initial configuration, cached).
SimdPhases simd_total_lagrangian();

}  // namespace ikspes::detail
