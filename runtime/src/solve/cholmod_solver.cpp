// LinearSolver::kCholmod (cholmod_solver.h). Without CHOLMOD in the build
// (SHELLIK_WITH_CHOLMOD off or not found) only the refusal is compiled.
#include "solve/cholmod_solver.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>

#include <Eigen/SparseCore>

#include "solve/normal_equations.h"

#if SHELLIK_HAVE_CHOLMOD
#include <cholmod.h>
#endif

namespace shellik::detail {

#if SHELLIK_HAVE_CHOLMOD

struct CholmodSolver::State : AllocatedObject {
  cholmod_common common{};
  bool started = false;
  cholmod_factor* factor = nullptr;   // supernodal, natural order (the matrix comes permuted)
  cholmod_sparse* permuted = nullptr; // lower triangle of P A Pᵀ, CHOLMOD-owned
  cholmod_dense* solution = nullptr;  // cholmod_solve2's X, Y, E: kept from solve to solve
  cholmod_dense* work_y = nullptr;
  cholmod_dense* work_e = nullptr;
  // The scalar matrix (upper triangle) NormalEquations fills, and where each
  // of its nonzeros goes in `permuted`.
  Eigen::SparseMatrix<double> scalar;
  Vector<std::int32_t> diag_pos;      // per unknown: its diagonal in `scalar`
  Vector<std::int32_t> target;        // per nonzero of `scalar`: its index in permuted->x
  Vector<std::int32_t> old_of_new;    // the fill-reducing order
  Vector<double> rhs;                 // the permuted right-hand side
  bool factored = false;

  ~State() {
    if (!started) return;
    cholmod_free_dense(&solution, &common);
    cholmod_free_dense(&work_y, &common);
    cholmod_free_dense(&work_e, &common);
    cholmod_free_factor(&factor, &common);
    cholmod_free_sparse(&permuted, &common);
    cholmod_finish(&common);
  }
};

bool CholmodSolver::available() { return true; }

CholmodSolver::CholmodSolver() = default;
CholmodSolver::~CholmodSolver() = default;

Status CholmodSolver::analyze(NormalEquations& equations) {
  state_ = std::make_unique<State>();
  State& s = *state_;
  cholmod_start(&s.common);
  s.started = true;
  cholmod_common& c = s.common;
  c.print = 0;                 // no printing: failures come back as Status or false
  c.error_handler = nullptr;
  c.supernodal = CHOLMOD_SUPERNODAL;
  c.quick_return_if_not_posdef = 1;  // a failed factorisation only raises the damping
  c.final_asis = 1;

  equations.build_scalar_pattern(&s.scalar, &s.diag_pos);
  const auto n = static_cast<std::int32_t>(s.scalar.cols());
  const auto nnz = static_cast<std::size_t>(s.scalar.nonZeros());

  // 1. The fill-reducing order of the whole pattern (CHOLMOD's default
  //    choice: AMD, and METIS when AMD's fill is poor; postordered), read off
  //    a symbolic analysis of the upper triangle as it is.
  cholmod_sparse upper{};
  upper.nrow = upper.ncol = static_cast<std::size_t>(n);
  upper.nzmax = nnz;
  upper.p = s.scalar.outerIndexPtr();
  upper.i = s.scalar.innerIndexPtr();
  upper.x = nullptr;
  upper.stype = 1;
  upper.itype = CHOLMOD_INT;
  upper.xtype = CHOLMOD_PATTERN;
  upper.dtype = CHOLMOD_DOUBLE;
  upper.sorted = 1;
  upper.packed = 1;
  cholmod_factor* ordering = cholmod_analyze(&upper, &c);
  if (ordering == nullptr || c.status < CHOLMOD_OK)
    return Status::error(ErrorCode::kNumericalFailure, "CHOLMOD could not order the normal equations (status %d)",
                         c.status);
  s.old_of_new.assign(static_cast<const std::int32_t*>(ordering->Perm),
                      static_cast<const std::int32_t*>(ordering->Perm) + n);
  cholmod_free_factor(&ordering, &c);
  Vector<std::int32_t> new_of_old(static_cast<std::size_t>(n));
  for (std::int32_t k = 0; k < n; ++k) new_of_old[static_cast<std::size_t>(s.old_of_new[static_cast<std::size_t>(k)])] = k;

  // 2. The lower triangle of P A Pᵀ, its rows sorted in each column, and the
  //    map from each nonzero of A to its place there.
  Vector<std::int32_t> count(static_cast<std::size_t>(n) + 1, 0);
  Vector<std::int32_t> entry_row(nnz), entry_col(nnz);
  const int* outer = s.scalar.outerIndexPtr();
  const int* inner = s.scalar.innerIndexPtr();
  for (std::int32_t j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const std::int32_t a = new_of_old[static_cast<std::size_t>(inner[p])];
      const std::int32_t b = new_of_old[static_cast<std::size_t>(j)];
      entry_row[static_cast<std::size_t>(p)] = std::max(a, b);
      entry_col[static_cast<std::size_t>(p)] = std::min(a, b);
      ++count[static_cast<std::size_t>(std::min(a, b)) + 1];
    }
  s.permuted = cholmod_allocate_sparse(static_cast<std::size_t>(n), static_cast<std::size_t>(n), nnz, 1, 1, -1,
                                       CHOLMOD_REAL, &c);
  if (s.permuted == nullptr) return Status::error(ErrorCode::kOutOfMemory, "CHOLMOD could not allocate the matrix");
  auto* col_start = static_cast<std::int32_t*>(s.permuted->p);
  auto* row = static_cast<std::int32_t*>(s.permuted->i);
  for (std::int32_t j = 0; j < n; ++j) count[static_cast<std::size_t>(j) + 1] += count[static_cast<std::size_t>(j)];
  std::copy(count.begin(), count.end(), col_start);
  Vector<std::int32_t> next(count.begin(), count.end() - 1);
  s.target.assign(nnz, 0);
  for (std::size_t p = 0; p < nnz; ++p) {
    const std::int32_t q = next[static_cast<std::size_t>(entry_col[p])]++;
    row[q] = entry_row[p];
    s.target[p] = q;
  }
  // Sort each column by row, carrying the map along (a permutation of each
  // column's slots).
  Vector<std::int32_t> slot_of(nnz);  // slot q in `permuted` ← nonzero of A
  for (std::size_t p = 0; p < nnz; ++p) slot_of[static_cast<std::size_t>(s.target[p])] = static_cast<std::int32_t>(p);
  Vector<std::pair<std::int32_t, std::int32_t>> column;
  for (std::int32_t j = 0; j < n; ++j) {
    column.clear();
    for (std::int32_t q = col_start[j]; q < col_start[j + 1]; ++q)
      column.emplace_back(row[q], slot_of[static_cast<std::size_t>(q)]);
    std::sort(column.begin(), column.end());
    for (std::int32_t q = col_start[j]; q < col_start[j + 1]; ++q) {
      const auto& [r, p] = column[static_cast<std::size_t>(q - col_start[j])];
      row[q] = r;
      s.target[static_cast<std::size_t>(p)] = q;
    }
  }

  // 3. Its supernodal symbolic factor in the natural order (no second
  //    ordering, no postorder: the order above is already postordered).
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_NATURAL;
  c.postorder = 0;
  s.factor = cholmod_analyze(s.permuted, &c);
  if (s.factor == nullptr || c.status < CHOLMOD_OK)
    return Status::error(ErrorCode::kNumericalFailure, "CHOLMOD's symbolic analysis failed (status %d)", c.status);
  const auto* perm = static_cast<const std::int32_t*>(s.factor->Perm);
  bool natural = s.factor->is_super != 0 && s.factor->ordering == CHOLMOD_NATURAL;
  for (std::int32_t k = 0; natural && k < n; ++k) natural = perm[k] == k;
  if (!natural)
    return Status::error(ErrorCode::kNumericalFailure, "CHOLMOD did not keep the given order in a supernodal factor");
  s.rhs.assign(static_cast<std::size_t>(n), 0.0);
  return Status::ok_status();
}

bool CholmodSolver::factorize(const NormalEquations& equations, const DenseVector& shift) {
  State& s = *state_;
  equations.fill_scalar_values(&s.scalar);
  double* values = s.scalar.valuePtr();
  for (std::size_t i = 0; i < s.diag_pos.size(); ++i)
    values[s.diag_pos[i]] += shift[static_cast<Eigen::Index>(i)];
  auto* permuted = static_cast<double*>(s.permuted->x);
  for (std::size_t p = 0; p < s.target.size(); ++p) permuted[s.target[p]] = values[p];
  const int ok = cholmod_factorize(s.permuted, s.factor, &s.common);
  s.factored = ok != 0 && s.common.status == CHOLMOD_OK && s.factor->minor == s.factor->n;
  return s.factored;
}

void CholmodSolver::solve(DenseVector& rhs) {
  State& s = *state_;
  const std::size_t n = s.rhs.size();
  if (!s.factored) {  // never reached by the solver (it solves after a good factorisation only)
    rhs.setConstant(0.0);
    return;
  }
  for (std::size_t k = 0; k < n; ++k) s.rhs[k] = rhs[s.old_of_new[k]];
  cholmod_dense b{};
  b.nrow = n;
  b.ncol = 1;
  b.nzmax = n;
  b.d = n;
  b.x = s.rhs.data();
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  if (!cholmod_solve2(CHOLMOD_A, s.factor, &b, nullptr, &s.solution, nullptr, &s.work_y, &s.work_e, &s.common)) {
    rhs.setConstant(std::numeric_limits<double>::quiet_NaN());  // a non-finite step: the damping goes up
    return;
  }
  const auto* x = static_cast<const double*>(s.solution->x);
  for (std::size_t k = 0; k < n; ++k) rhs[s.old_of_new[k]] = x[k];
}

std::size_t CholmodSolver::memory_bytes() const {
  if (!state_) return 0;
  const State& s = *state_;
  return sizeof(State) + s.common.memory_inuse +
         static_cast<std::size_t>(s.scalar.nonZeros()) * (sizeof(double) + sizeof(int)) +
         static_cast<std::size_t>(s.scalar.cols() + 1) * sizeof(int) +
         sizeof(std::int32_t) * (s.diag_pos.size() + s.target.size() + s.old_of_new.size()) +
         sizeof(double) * s.rhs.size();
}

double CholmodSolver::factor_nonzeros() const {
  return state_ && state_->factor ? static_cast<double>(state_->common.lnz) : 0.0;
}

#else  // no CHOLMOD in this build: Solver::create refuses kCholmod before any of these

struct CholmodSolver::State : AllocatedObject {};
bool CholmodSolver::available() { return false; }
CholmodSolver::CholmodSolver() = default;
CholmodSolver::~CholmodSolver() = default;
Status CholmodSolver::analyze(NormalEquations&) {
  return Status::error(ErrorCode::kInvalidArgument, "this build of shellik has no CHOLMOD (SHELLIK_WITH_CHOLMOD)");
}
bool CholmodSolver::factorize(const NormalEquations&, const DenseVector&) { return false; }
void CholmodSolver::solve(DenseVector&) {}
std::size_t CholmodSolver::memory_bytes() const { return 0; }
double CholmodSolver::factor_nonzeros() const { return 0.0; }

#endif

}  // namespace shellik::detail
