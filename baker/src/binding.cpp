#include "shellik/baker/binding.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#if SHELLIK_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include "many_rhs_cholesky.h"
#include "run_workers.h"

namespace shellik::baker {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// Clamped cotangent Laplacian (positive semi-definite) and lumped masses.
void build_laplacian(std::span<const Vec3> x, std::span<const Triangle> triangles, SparseMatrix* L,
                     Eigen::VectorXd* mass) {
  const auto n = static_cast<Eigen::Index>(x.size());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(triangles.size() * 12);
  *mass = Eigen::VectorXd::Zero(n);
  double total_area = 0;
  for (const Triangle& t : triangles) total_area += 0.5 * (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).norm();
  const double mean_area = total_area / std::max<double>(1.0, static_cast<double>(triangles.size()));
  for (const Triangle& t : triangles) {
    const double area = 0.5 * (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).norm();
    for (int c = 0; c < 3; ++c) {
      const std::int32_t i = t[c], j = t[(c + 1) % 3], k = t[(c + 2) % 3];
      // The angle at k is opposite the edge (i, j).
      const Vec3 a = x[i] - x[k], b = x[j] - x[k];
      const double cross = std::max(a.cross(b).norm(), 1e-12 * mean_area);
      const double w = std::max(0.5 * a.dot(b) / cross, 1e-3);  // clamp: keep L an M-matrix
      entries.emplace_back(i, j, -w);
      entries.emplace_back(j, i, -w);
      entries.emplace_back(i, i, w);
      entries.emplace_back(j, j, w);
      (*mass)[i] += std::max(area, 1e-6 * mean_area) / 3.0;
    }
  }
  L->resize(n, n);
  L->setFromTriplets(entries.begin(), entries.end());
}

struct TopK {
  float weight[kMaxInfluences];
  std::uint32_t index[kMaxInfluences];
};

// Inserts (w, j) into a list sorted by weight descending, ties by index.
void insert(TopK* list, std::uint32_t k, float w, std::uint32_t j) {
  std::uint32_t pos = k;
  while (pos > 0 && (w > list->weight[pos - 1] || (w == list->weight[pos - 1] && j < list->index[pos - 1]))) --pos;
  if (pos >= k) return;
  for (std::uint32_t m = k - 1; m > pos; --m) {
    list->weight[m] = list->weight[m - 1];
    list->index[m] = list->index[m - 1];
  }
  list->weight[pos] = w;
  list->index[pos] = j;
}

}  // namespace

Status compute_binding(std::span<const Vec3> fine_rest, std::span<const Triangle> fine_triangles,
                       std::span<const std::int32_t> coarse_fine_vertex, const BindingOptions& options,
                       std::vector<Influences>* out) {
  const std::size_t n = fine_rest.size(), nc = coarse_fine_vertex.size();
  const std::uint32_t K = options.max_influences;
  if (K < 1 || K > kMaxInfluences)
    return Status::error(ErrorCode::kInvalidArgument, "binding: max_influences %u must lie in 1..%u", K, kMaxInfluences);
  if (nc == 0 || n == 0) return Status::error(ErrorCode::kEmptyMesh, "binding: no coarse or no fine vertices");
  std::vector<std::int32_t> coarse_of(n, -1);
  for (std::size_t j = 0; j < nc; ++j) {
    const std::int32_t f = coarse_fine_vertex[j];
    if (f < 0 || static_cast<std::size_t>(f) >= n || coarse_of[static_cast<std::size_t>(f)] >= 0)
      return Status::error(ErrorCode::kIndexOutOfRange, "binding: coarse vertex %zu names fine vertex %d (of %zu, or twice)",
                           j, f, n);
    coarse_of[static_cast<std::size_t>(f)] = static_cast<std::int32_t>(j);
  }

  SparseMatrix L;
  Eigen::VectorXd mass;
  build_laplacian(fine_rest, fine_triangles, &L, &mass);
  const SparseMatrix A = L * mass.cwiseInverse().asDiagonal() * L;  // bi-Laplacian, symmetric

  // Free unknowns are the fine vertices that are not coarse.
  std::vector<std::int32_t> free_index(n, -1);
  std::vector<std::int32_t> free_vertex;
  for (std::size_t v = 0; v < n; ++v)
    if (coarse_of[v] < 0) {
      free_index[v] = static_cast<std::int32_t>(free_vertex.size());
      free_vertex.push_back(static_cast<std::int32_t>(v));
    }
  const auto nf = static_cast<Eigen::Index>(free_vertex.size());

  std::vector<TopK> best(n);
  for (auto& b : best) {
    std::fill(std::begin(b.weight), std::end(b.weight), -INFINITY);
    std::fill(std::begin(b.index), std::end(b.index), 0u);
  }
  for (std::size_t j = 0; j < nc; ++j) insert(&best[static_cast<std::size_t>(coarse_fine_vertex[j])], K, 1.0f,
                                              static_cast<std::uint32_t>(j));

  if (nf > 0) {
    // A_ff and the coupling columns −A_fa, one per coarse vertex.
    std::vector<Eigen::Triplet<double>> ff;
    SparseMatrix Afa(nf, static_cast<Eigen::Index>(nc));
    std::vector<Eigen::Triplet<double>> fa;
    for (Eigen::Index col = 0; col < A.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(A, col); it; ++it) {
        const std::int32_t r = free_index[static_cast<std::size_t>(it.row())];
        if (r < 0) continue;
        const std::int32_t c = free_index[static_cast<std::size_t>(col)];
        if (c >= 0) ff.emplace_back(r, c, it.value());
        else fa.emplace_back(r, coarse_of[static_cast<std::size_t>(col)], it.value());
      }
    SparseMatrix Aff(nf, nf);
    Aff.setFromTriplets(ff.begin(), ff.end());
    Afa.setFromTriplets(fa.begin(), fa.end());
#if SHELLIK_HAVE_CHOLMOD
    // Opt-in (SHELLIK_USE_CHOLMOD, GPL): CHOLMOD's supernodal factor solves a
    // block of right-hand sides with dense BLAS-3 kernels.
    Eigen::CholmodSupernodalLLT<SparseMatrix> factor;
    factor.compute(Aff);
    const bool factored = factor.info() == Eigen::Success;
#else
    detail::ManyRhsCholesky factor;
    const bool factored = factor.compute(Aff);
#endif
    if (!factored)
      return Status::error(ErrorCode::kNumericalFailure,
                           "binding: the bi-Laplacian of the fine mesh could not be factored (is every part of the mesh "
                           "connected to a coarse vertex?)");

    // Batches of right-hand sides; each column updates the top-K lists of
    // the free vertices it reaches. The result does not depend on the batch.
    const Eigen::Index batch = std::max<Eigen::Index>(
        16, std::min<Eigen::Index>(256, static_cast<Eigen::Index>(32'000'000 / std::max<Eigen::Index>(nf, 1))));
    detail::RowMajorMatrix sol, work;  // two nf x batch blocks, reused by every batch
    for (Eigen::Index first = 0; first < static_cast<Eigen::Index>(nc); first += batch) {
      const Eigen::Index count = std::min<Eigen::Index>(batch, static_cast<Eigen::Index>(nc) - first);
#if SHELLIK_HAVE_CHOLMOD
      const Eigen::MatrixXd rhs = -Eigen::MatrixXd(Afa.middleCols(first, count));
      sol = factor.solve(rhs);
#else
      sol.setZero(nf, count);
      sol -= Afa.middleCols(first, count);  // −A_fa, straight into the row-major block
      factor.solve_in_place(&sol, &work, options.threads);
#endif
      // Rows split over the workers: each vertex's list is touched by one thread.
      const std::int32_t workers = std::max<std::int32_t>(1, options.threads);
      auto scan = [&](std::int64_t w) {
        const Eigen::Index begin = nf * w / workers, end = nf * (w + 1) / workers;
        for (Eigen::Index r = begin; r < end; ++r) {  // per vertex the columns in order, as before
          TopK& list = best[static_cast<std::size_t>(free_vertex[static_cast<std::size_t>(r)])];
          for (Eigen::Index c = 0; c < count; ++c) {
            const auto value = static_cast<float>(sol(r, c));
            if (value >= list.weight[K - 1]) insert(&list, K, value, static_cast<std::uint32_t>(first + c));
          }
        }
      };
      detail::run_workers(workers, scan);
    }
  }

  out->assign(n, Influences{});
  for (std::size_t v = 0; v < n; ++v) {
    Influences& inf = (*out)[v];
    std::fill(std::begin(inf.index), std::end(inf.index), 0u);
    std::fill(std::begin(inf.weight), std::end(inf.weight), 0.0f);
    double sum = 0;
    for (std::uint32_t k = 0; k < K; ++k)
      if (std::isfinite(best[v].weight[k]) && best[v].weight[k] > 0.0f) sum += best[v].weight[k];
    if (!(sum > 0.0))
      return Status::error(ErrorCode::kNumericalFailure,
                           "binding: fine vertex %zu got no positive coarse weight (a part of the mesh without coarse "
                           "vertices?)",
                           v);
    std::uint32_t slot = 0;
    for (std::uint32_t k = 0; k < K; ++k)
      if (std::isfinite(best[v].weight[k]) && best[v].weight[k] > 0.0f) {
        inf.index[slot] = best[v].index[k];
        inf.weight[slot] = static_cast<float>(best[v].weight[k] / sum);
        ++slot;
      }
  }
  return Status::ok_status();
}

std::vector<Influences> compose_binding(std::span<const Influences> fine_to_mid, std::span<const Influences> mid_to_coarse,
                                        std::uint32_t max_influences) {
  const std::uint32_t K = std::clamp<std::uint32_t>(max_influences, 1, kMaxInfluences);
  std::vector<Influences> out(fine_to_mid.size());
  std::vector<std::pair<std::uint32_t, double>> terms;  // (coarse index, weight)
  for (std::size_t v = 0; v < fine_to_mid.size(); ++v) {
    terms.clear();
    for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
      const float w = fine_to_mid[v].weight[k];
      if (w == 0.0f) continue;
      const Influences& mid = mid_to_coarse[fine_to_mid[v].index[k]];
      for (std::uint32_t m = 0; m < kMaxInfluences; ++m)
        if (mid.weight[m] != 0.0f) terms.emplace_back(mid.index[m], static_cast<double>(w) * mid.weight[m]);
    }
    // Sum per coarse vertex, then the K largest (ties by index: deterministic).
    std::sort(terms.begin(), terms.end());
    std::size_t unique = 0;
    for (std::size_t i = 0; i < terms.size(); ++i) {
      if (unique > 0 && terms[unique - 1].first == terms[i].first) terms[unique - 1].second += terms[i].second;
      else terms[unique++] = terms[i];
    }
    terms.resize(unique);
    std::sort(terms.begin(), terms.end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second > b.second : a.first < b.first;
    });
    double sum = 0;
    const std::size_t keep = std::min<std::size_t>(K, terms.size());
    for (std::size_t i = 0; i < keep; ++i) sum += terms[i].second;
    Influences& inf = out[v];
    std::fill(std::begin(inf.index), std::end(inf.index), 0u);
    std::fill(std::begin(inf.weight), std::end(inf.weight), 0.0f);
    for (std::size_t i = 0; i < keep; ++i) {
      inf.index[i] = terms[i].first;
      inf.weight[i] = static_cast<float>(terms[i].second / sum);
    }
  }
  return out;
}

}  // namespace shellik::baker
