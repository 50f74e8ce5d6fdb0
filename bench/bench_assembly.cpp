// bench_assembly: one Gauss–Newton assembly (JᵀJ, Jᵀr and the energy) and one
// energy evaluation of a real character's coarse level, per kernel set
// (issue 32: an iteration at the price of its factorisation). White-box: it
// drives the runtime's NormalEquations directly, on the build's creature.shk
// at its coarsest level (the crowd's level), α solved for, the placement
// anchor on, at a pose moved off rest.
//
//   Assembly/assemble/<set>   NormalEquations::assemble
//   Assembly/evaluate/<set>   NormalEquations::evaluate (the line search's call)
//   Assembly/factorize/<set>  BlockCholesky::factorize of that system, damped
//                             as a frame's first iteration is (the price an
//                             iteration is measured against)
//   Assembly/solve/<set>      BlockCholesky::solve, one right-hand side
//
// <set>: reference (the portable kernels with the per-term border scatter,
// the bits of every earlier build), portable_gather, avx2.
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "solve/block_cholesky.h"
#include "solve/block_kernels.h"
#include "solve/normal_equations.h"

namespace shellik::bench {
namespace {

struct Character {
  std::string error;
  std::vector<std::byte> bytes;
  Asset asset;
  std::vector<std::uint8_t> fixed;
  std::vector<Vec3> x;
  std::vector<double> alpha;
};

const Character& character() {
  static Character* c = nullptr;
  if (c) return *c;
  c = new Character();
  const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / "creature.shk";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    c->error = path.string() + " not built (the shellik_content_assets target makes it)";
    return *c;
  }
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  c->bytes.resize(raw.size());
  std::memcpy(c->bytes.data(), raw.data(), raw.size());
  if (Status s = Asset::open(c->bytes, &c->asset); !s.ok()) {
    c->error = s.message();
    return *c;
  }
  const ShellModel& model = c->asset.level(c->asset.level_count() - 1).model;
  c->fixed.assign(static_cast<std::size_t>(model.vertex_count()), 0);
  for (std::uint32_t v : c->asset.level(c->asset.level_count() - 1).handle_vertices) c->fixed[v] = 1;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01 * model.bbox_diagonal());
  c->x.assign(model.rest_positions().begin(), model.rest_positions().end());
  for (Vec3& p : c->x) p += Vec3(noise(rng), noise(rng), noise(rng));
  c->alpha.assign(static_cast<std::size_t>(model.example_count()), 1.0 / model.example_count());
  return *c;
}

// The creature's coarse system with kernel set `isa`, α solved, the anchor
// on; false (the state skipped, saying why) where there is none.
struct System {
  const Character* character = nullptr;
  const detail::BlockKernels* kernels = nullptr;
  detail::NormalEquations eq;
  detail::EnergyParams params;
};

bool make_system(benchmark::State& state, detail::KernelIsa isa, System* s) {
  const Character& c = character();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return false;
  }
  s->kernels = detail::find_block_kernels(isa);
  if (s->kernels == nullptr) {
    state.SkipWithError("this CPU does not run these kernels");
    return false;
  }
  s->character = &c;
  s->eq.build(c.asset.level(c.asset.level_count() - 1).model, c.fixed, {}, true, s->kernels);
  s->params.rho = 1e-3;
  s->params.anchor = 10.0;
  s->params.alpha_prev = c.alpha;
  s->eq.set_stiffness(s->params);
  return true;
}

void run(benchmark::State& state, detail::KernelIsa isa, bool assemble) {
  System s;
  if (!make_system(state, isa, &s)) return;
  const Character& c = *s.character;
  double energy = 0.0;
  for (auto _ : state) {
    energy += assemble ? s.eq.assemble(c.x, c.alpha, s.params).total() : s.eq.evaluate(c.x, c.alpha, s.params).total();
    benchmark::DoNotOptimize(energy);
  }
  const ShellModel& model = c.asset.level(c.asset.level_count() - 1).model;
  state.counters["vertices"] = model.vertex_count();
  state.counters["examples"] = model.example_count();
}

void run_factor(benchmark::State& state, detail::KernelIsa isa, bool factorize) {
  System s;
  if (!make_system(state, isa, &s)) return;
  detail::NormalEquations& eq = s.eq;
  eq.assemble(s.character->x, s.character->alpha, s.params);
  Eigen::VectorXd shift(eq.unknown_count());
  eq.damping_shift(1e-8, shift);  // SolveSettings' initial ν
  detail::BlockCholesky chol;
  chol.analyze(eq.pattern(), eq.border_size(), s.kernels);
  if (!chol.factorize(eq.blocks(), eq.border_cols(), eq.border_diag(), shift)) {
    state.SkipWithError("the system did not factorise");
    return;
  }
  Eigen::VectorXd x = -eq.gradient();
  for (auto _ : state) {
    if (factorize) {
      benchmark::DoNotOptimize(chol.factorize(eq.blocks(), eq.border_cols(), eq.border_diag(), shift));
    } else {
      x = -eq.gradient();
      chol.solve(x);
      benchmark::DoNotOptimize(x.data());
    }
  }
  state.counters["factor_blocks"] = chol.factor_block_count();
  state.counters["border"] = eq.border_size();
}

BENCHMARK_CAPTURE(run, assemble_reference, detail::KernelIsa::kPortable, true)->Name("Assembly/assemble/reference");
BENCHMARK_CAPTURE(run, assemble_portable_gather, detail::KernelIsa::kPortableGather, true)
    ->Name("Assembly/assemble/portable_gather");
BENCHMARK_CAPTURE(run, assemble_avx2, detail::KernelIsa::kAvx2, true)->Name("Assembly/assemble/avx2");
BENCHMARK_CAPTURE(run, evaluate_reference, detail::KernelIsa::kPortable, false)->Name("Assembly/evaluate/reference");
BENCHMARK_CAPTURE(run, evaluate_avx2, detail::KernelIsa::kAvx2, false)->Name("Assembly/evaluate/avx2");
BENCHMARK_CAPTURE(run_factor, factorize_reference, detail::KernelIsa::kPortable, true)->Name("Assembly/factorize/reference");
BENCHMARK_CAPTURE(run_factor, factorize_avx2, detail::KernelIsa::kAvx2, true)->Name("Assembly/factorize/avx2");
BENCHMARK_CAPTURE(run_factor, solve_avx2, detail::KernelIsa::kAvx2, false)->Name("Assembly/solve/avx2");

}  // namespace
}  // namespace shellik::bench
