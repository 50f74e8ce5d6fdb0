// bench_lockstep: is a lockstep solve across instances worth building
// (issue 24 item 1)? It measures the one kernel where lockstep is cleanest,
// the block Cholesky factorisation and its two triangular solves, on four
// real systems of one asset level:
//
//   Lockstep/per_instance   the runtime's BlockCholesky (AVX2 kernels: each
//                           3x3 block padded to 4x3, one instance at a time),
//                           four factorisations and solves
//   Lockstep/four_lanes     one factorisation of all four in SIMD lanes
//                           (structure of arrays: each block entry is a
//                           4-double register, lane l = instance l), the
//                           same elimination order, the same pattern of L
//
// The systems are the normal equations of the build's creature.shk at its
// coarsest level (the crowd's level), assembled at four poses, without the α
// border (both rows leave it out). The lanes' solutions are checked against
// the per-instance ones before anything is timed. BENCHMARKS.md, "Crowds:
// what lockstep would buy".
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "solve/block_cholesky.h"
#include "solve/normal_equations.h"

namespace shellik::bench {
namespace {

constexpr int kLanes = 4;
using Lane = double __attribute__((vector_size(32)));

// One 3x3 block of L for four instances: m[3c + r] = M(r, c), a lane each.
struct alignas(32) LaneBlock {
  Lane m[9];
};

// The runtime's symbolic factor (BlockCholesky::analyze): the lanes use the
// same elimination order and the same pattern of L.
using Structure = detail::BlockCholesky::Symbolic;

// The factorisation of four systems of one structure in lanes: the same
// left-looking elimination as BlockCholesky::factorize, every operation on
// four instances at once.
class LaneCholesky {
 public:
  explicit LaneCholesky(const Structure& s) : s_(s) {
    l_.resize(s.l_row.size());
    inv_diag_.resize(static_cast<std::size_t>(s.n));
    work_.resize(static_cast<std::size_t>(s.n));
    x_.resize(3 * static_cast<std::size_t>(s.n));
  }

  // blocks[l], shift[l]: instance l's input (upper blocks in pattern order, and
  // its diagonal shift in the original order).
  bool factorize(const std::span<const detail::Block3> blocks[kLanes], const Eigen::VectorXd* shift[kLanes]) {
    for (LaneBlock& b : l_) b = LaneBlock{};
    for (std::size_t p = 0; p < blocks[0].size(); ++p) {
      LaneBlock& out = l_[static_cast<std::size_t>(s_.input_to_l[p])];
      const bool t = s_.input_transposed[p] != 0;
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
          for (int l = 0; l < kLanes; ++l) out.m[3 * c + r][l] = t ? blocks[l][p](c, r) : blocks[l][p](r, c);
    }
    for (std::int32_t j = 0; j < s_.n; ++j) {
      LaneBlock& d = l_[static_cast<std::size_t>(s_.l_start[static_cast<std::size_t>(j)])];
      const auto o = 3 * s_.old_of_new[static_cast<std::size_t>(j)];
      for (int c = 0; c < 3; ++c)
        for (int l = 0; l < kLanes; ++l) d.m[4 * c][l] += (*shift[l])[o + c];
    }
    for (std::int32_t j = 0; j < s_.n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const std::int32_t begin = s_.l_start[uj], end = s_.l_start[uj + 1];
      for (std::int32_t p = begin; p < end; ++p)
        work_[static_cast<std::size_t>(s_.l_row[static_cast<std::size_t>(p)])] = l_[static_cast<std::size_t>(p)];
      for (std::int32_t q = s_.row_start[uj]; q < s_.row_start[uj + 1]; ++q) {
        const std::int32_t col = s_.row_col[static_cast<std::size_t>(q)];
        const std::int32_t pos = s_.row_pos[static_cast<std::size_t>(q)];
        const LaneBlock b = l_[static_cast<std::size_t>(pos)];
        for (std::int32_t p = pos; p < s_.l_start[static_cast<std::size_t>(col) + 1]; ++p) {
          const LaneBlock& a = l_[static_cast<std::size_t>(p)];
          LaneBlock& w = work_[static_cast<std::size_t>(s_.l_row[static_cast<std::size_t>(p)])];
          // W -= A Bᵀ: W(r, c) -= Σ_k A(r, k) B(c, k).
          for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r)
              w.m[3 * c + r] -= a.m[r] * b.m[c] + a.m[3 + r] * b.m[3 + c] + a.m[6 + r] * b.m[6 + c];
        }
      }
      const LaneBlock& w = work_[uj];
      const Lane a00 = w.m[0];
      const Lane l00 = lane_sqrt(a00), l10 = w.m[1] / l00, l20 = w.m[2] / l00;
      const Lane a11 = w.m[4] - l10 * l10;
      const Lane l11 = lane_sqrt(a11), l21 = (w.m[5] - l20 * l10) / l11;
      const Lane a22 = w.m[8] - l20 * l20 - l21 * l21;
      const Lane l22 = lane_sqrt(a22);
      for (int l = 0; l < kLanes; ++l)
        if (!(a00[l] > 0.0 && a11[l] > 0.0 && a22[l] > 0.0)) return false;
      LaneBlock ll{}, inv{};
      ll.m[0] = l00; ll.m[1] = l10; ll.m[2] = l20; ll.m[4] = l11; ll.m[5] = l21; ll.m[8] = l22;
      inv.m[0] = 1.0 / l00;
      inv.m[4] = 1.0 / l11;
      inv.m[8] = 1.0 / l22;
      inv.m[1] = -l10 * inv.m[0] / l11;
      inv.m[5] = -l21 * inv.m[4] / l22;
      inv.m[2] = -(l20 * inv.m[0] + l21 * inv.m[1]) / l22;
      l_[static_cast<std::size_t>(begin)] = ll;
      inv_diag_[uj] = inv;
      // L(p) = W(row p) · inv(L(j,j))ᵀ.
      for (std::int32_t p = begin + 1; p < end; ++p) {
        const LaneBlock& src = work_[static_cast<std::size_t>(s_.l_row[static_cast<std::size_t>(p)])];
        LaneBlock& out = l_[static_cast<std::size_t>(p)];
        for (int c = 0; c < 3; ++c)
          for (int r = 0; r < 3; ++r)
            out.m[3 * c + r] = src.m[r] * inv.m[c] + src.m[3 + r] * inv.m[3 + c] + src.m[6 + r] * inv.m[6 + c];
      }
    }
    return true;
  }

  // In place on four right-hand sides (rhs[l], 3n entries, original order).
  void solve(Eigen::VectorXd* rhs[kLanes]) {
    const std::int32_t n = s_.n;
    for (std::int32_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c)
        for (int l = 0; l < kLanes; ++l)
          x_[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(c)][l] =
              (*rhs[l])[3 * s_.old_of_new[static_cast<std::size_t>(i)] + c];
    for (std::int32_t j = 0; j < n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const Lane xj[3] = {x_[3 * uj], x_[3 * uj + 1], x_[3 * uj + 2]};
      const LaneBlock& inv = inv_diag_[uj];
      Lane y[3];
      for (int r = 0; r < 3; ++r) y[r] = inv.m[r] * xj[0] + inv.m[3 + r] * xj[1] + inv.m[6 + r] * xj[2];
      for (int r = 0; r < 3; ++r) x_[3 * uj + static_cast<std::size_t>(r)] = y[r];
      for (std::int32_t p = s_.l_start[uj] + 1; p < s_.l_start[uj + 1]; ++p) {
        const LaneBlock& a = l_[static_cast<std::size_t>(p)];
        const auto row = 3 * static_cast<std::size_t>(s_.l_row[static_cast<std::size_t>(p)]);
        for (int r = 0; r < 3; ++r) x_[row + static_cast<std::size_t>(r)] -= a.m[r] * y[0] + a.m[3 + r] * y[1] + a.m[6 + r] * y[2];
      }
    }
    for (std::int32_t j = n - 1; j >= 0; --j) {
      const auto uj = static_cast<std::size_t>(j);
      Lane acc[3] = {x_[3 * uj], x_[3 * uj + 1], x_[3 * uj + 2]};
      for (std::int32_t p = s_.l_start[uj] + 1; p < s_.l_start[uj + 1]; ++p) {
        const LaneBlock& a = l_[static_cast<std::size_t>(p)];
        const auto row = 3 * static_cast<std::size_t>(s_.l_row[static_cast<std::size_t>(p)]);
        for (int c = 0; c < 3; ++c)
          acc[c] -= a.m[3 * c] * x_[row] + a.m[3 * c + 1] * x_[row + 1] + a.m[3 * c + 2] * x_[row + 2];
      }
      const LaneBlock& inv = inv_diag_[uj];
      for (int c = 0; c < 3; ++c)
        x_[3 * uj + static_cast<std::size_t>(c)] = inv.m[3 * c] * acc[0] + inv.m[3 * c + 1] * acc[1] + inv.m[3 * c + 2] * acc[2];
    }
    for (std::int32_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c)
        for (int l = 0; l < kLanes; ++l)
          (*rhs[l])[3 * s_.old_of_new[static_cast<std::size_t>(i)] + c] = x_[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(c)][l];
  }

 private:
  static Lane lane_sqrt(Lane v) {
    Lane out;
    for (int l = 0; l < kLanes; ++l) out[l] = std::sqrt(v[l]);
    return out;
  }

  const Structure& s_;
  std::vector<LaneBlock> l_, inv_diag_, work_;
  std::vector<Lane> x_;
};

struct Systems {
  std::string error;
  std::vector<std::byte> bytes;
  Asset asset;
  std::unique_ptr<detail::NormalEquations> eq[kLanes];
  std::vector<detail::Block3> blocks[kLanes];
  Eigen::VectorXd shift[kLanes], rhs[kLanes];
  detail::BlockCholesky analyzed;  // its symbolic() is the lanes' structure
  Structure structure;
};

const Systems& systems() {
  static std::unique_ptr<Systems> s;
  if (s) return *s;
  s = std::make_unique<Systems>();
  const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / "creature.shk";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    s->error = path.string() + " not built (the shellik_content_assets target makes it)";
    return *s;
  }
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  s->bytes.resize(raw.size());
  std::memcpy(s->bytes.data(), raw.data(), raw.size());
  if (Status st = Asset::open(s->bytes, &s->asset); !st.ok()) {
    s->error = st.message();
    return *s;
  }
  const AssetLevel& level = s->asset.level(s->asset.level_count() - 1);
  const ShellModel& model = level.model;
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(model.vertex_count()), 0);
  for (std::uint32_t v : level.handle_vertices) fixed[v] = 1;
  const std::vector<double> alpha_prev(static_cast<std::size_t>(model.example_count()), 0.0);
  for (int l = 0; l < kLanes; ++l) {
    // Four poses: the rest pose moved a little, a different way each.
    std::mt19937 rng(static_cast<unsigned>(11 + l));
    std::normal_distribution<double> noise(0.0, 0.01 * model.bbox_diagonal());
    std::vector<Vec3> x(model.rest_positions().begin(), model.rest_positions().end());
    for (Vec3& p : x) p += Vec3(noise(rng), noise(rng), noise(rng));
    s->eq[l] = std::make_unique<detail::NormalEquations>();
    detail::NormalEquations& eq = *s->eq[l];
    eq.build(model, fixed, {}, false);
    detail::EnergyParams params;
    params.alpha_prev = alpha_prev;
    eq.set_stiffness(params);
    eq.assemble(x, alpha_prev, params);
    s->blocks[l].assign(eq.blocks().begin(), eq.blocks().end());
    s->shift[l].setZero(eq.unknown_count());
    eq.damping_shift(1e-3, s->shift[l]);
    s->rhs[l] = -eq.gradient();
  }
  s->analyzed.analyze(s->eq[0]->pattern(), 0);
  s->structure = s->analyzed.symbolic();
  return *s;
}

bool check(benchmark::State& state) {
  // The lanes are built for AVX2 and FMA (bench/CMakeLists.txt).
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    state.SkipWithError("this CPU has no AVX2/FMA");
    return false;
  }
  const Systems& s = systems();
  if (!s.error.empty()) {
    state.SkipWithError(s.error.c_str());
    return false;
  }
  return true;
}

void BM_PerInstance(benchmark::State& state) {
  if (!check(state)) return;
  const Systems& s = systems();
  detail::BlockCholesky chol[kLanes];
  for (int l = 0; l < kLanes; ++l) chol[l].analyze(s.eq[l]->pattern(), 0);
  const Eigen::MatrixXd no_border(0, 0);
  const detail::BorderMatrix no_cols(s.shift[0].size(), 0);
  Eigen::VectorXd x[kLanes];
  for (auto _ : state) {
    for (int l = 0; l < kLanes; ++l) {
      if (!chol[l].factorize(s.blocks[l], no_cols, no_border, s.shift[l])) state.SkipWithError("not positive definite");
      x[l] = s.rhs[l];
      chol[l].solve(x[l]);
    }
    benchmark::DoNotOptimize(x[0].data());
  }
  state.SetLabel(chol[0].kernel_name());
  state.counters["instances"] = kLanes;
}

void BM_FourLanes(benchmark::State& state) {
  if (!check(state)) return;
  const Systems& s = systems();
  LaneCholesky lanes(s.structure);
  std::span<const detail::Block3> blocks[kLanes];
  const Eigen::VectorXd* shift[kLanes];
  Eigen::VectorXd x[kLanes];
  Eigen::VectorXd* rhs[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    blocks[l] = s.blocks[l];
    shift[l] = &s.shift[l];
    rhs[l] = &x[l];
  }
  // The lanes against the runtime's factor, before any timing.
  {
    double worst = 0.0;
    for (int l = 0; l < kLanes; ++l) x[l] = s.rhs[l];
    if (!lanes.factorize(blocks, shift)) state.SkipWithError("lanes: not positive definite");
    lanes.solve(rhs);
    for (int l = 0; l < kLanes; ++l) {
      detail::BlockCholesky chol;
      chol.analyze(s.eq[l]->pattern(), 0);
      chol.factorize(s.blocks[l], detail::BorderMatrix(s.shift[l].size(), 0), Eigen::MatrixXd(0, 0), s.shift[l]);
      Eigen::VectorXd ref = s.rhs[l];
      chol.solve(ref);
      worst = std::max(worst, (ref - x[l]).norm() / ref.norm());
    }
    state.counters["relative_difference"] = worst;
    if (!(worst < 1e-9)) state.SkipWithError("lanes: the solutions differ from BlockCholesky's");
  }
  for (auto _ : state) {
    for (int l = 0; l < kLanes; ++l) x[l] = s.rhs[l];
    if (!lanes.factorize(blocks, shift)) state.SkipWithError("not positive definite");
    lanes.solve(rhs);
    benchmark::DoNotOptimize(x[0].data());
  }
  state.counters["instances"] = kLanes;
  state.counters["unknowns"] = static_cast<double>(s.shift[0].size());
  state.counters["factor_blocks"] = static_cast<double>(s.structure.l_row.size());
}

}  // namespace

BENCHMARK(BM_PerInstance)->Name("Lockstep/per_instance")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FourLanes)->Name("Lockstep/four_lanes")->Unit(benchmark::kMicrosecond);

}  // namespace shellik::bench
