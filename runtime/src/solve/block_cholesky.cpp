#include "block_cholesky.h"

#include <algorithm>

#include "block_ordering.h"
#include "shellik/allocator.h"

namespace shellik::detail {

void BlockCholesky::analyze(const BlockPattern& pattern, std::int32_t border, const BlockKernels* kernels,
                            std::span<const std::int32_t> given_order) {
  const std::int32_t n = pattern.block_count;
  n_ = n;
  border_ = border;
  const auto un = static_cast<std::size_t>(n);

  // Fill-reducing ordering: the one given (the baker's, restricted to the
  // free vertices), else AMD or reverse Cuthill–McKee, whichever needs fewer
  // block updates (block_ordering.h).
  {
    if (!given_order.empty()) {
      old_of_new_.assign(given_order.begin(), given_order.end());
      SymbolicFactor factor = symbolic_factor(pattern, old_of_new_);
      l_start_ = std::move(factor.col_start);
      l_row_ = std::move(factor.row);
      ordering_ = "given";
    } else {
      OrderingChoice choice = choose_fill_reducing_order(pattern);
      old_of_new_ = std::move(choice.old_of_new);
      l_start_ = std::move(choice.factor.col_start);
      l_row_ = std::move(choice.factor.row);
      ordering_ = choice.name;
    }
    new_of_old_.assign(un, 0);
    for (std::int32_t i = 0; i < n; ++i) new_of_old_[static_cast<std::size_t>(old_of_new_[static_cast<std::size_t>(i)])] = i;
  }
  kernels_ = kernels != nullptr ? kernels : find_block_kernels(KernelIsa::kBest);
  l_.assign(l_row_.size(), PaddedBlock{});
  inv_diag_.assign(un, PaddedBlock{});
  work_.assign(un, PaddedBlock{});

  // Row lists: for each row i, the columns k < i holding a block in row i.
  row_start_.assign(un + 1, 0);
  for (std::int32_t k = 0; k < n; ++k)
    for (std::int32_t p = l_start_[static_cast<std::size_t>(k)] + 1; p < l_start_[static_cast<std::size_t>(k) + 1]; ++p)
      ++row_start_[static_cast<std::size_t>(l_row_[static_cast<std::size_t>(p)]) + 1];
  for (std::size_t i = 0; i < un; ++i) row_start_[i + 1] += row_start_[i];
  row_col_.assign(static_cast<std::size_t>(row_start_.back()), 0);
  row_pos_.assign(static_cast<std::size_t>(row_start_.back()), 0);
  {
    Vector<std::int32_t> fill(row_start_.begin(), row_start_.end() - 1);
    for (std::int32_t k = 0; k < n; ++k)
      for (std::int32_t p = l_start_[static_cast<std::size_t>(k)] + 1; p < l_start_[static_cast<std::size_t>(k) + 1]; ++p) {
        const auto i = static_cast<std::size_t>(l_row_[static_cast<std::size_t>(p)]);
        row_col_[static_cast<std::size_t>(fill[i])] = k;
        row_pos_[static_cast<std::size_t>(fill[i])] = p;
        ++fill[i];
      }
  }

  // Where every input block lands in L.
  input_to_l_.assign(pattern.row.size(), 0);
  input_transposed_.assign(pattern.row.size(), 0);
  for (std::int32_t j = 0; j < n; ++j)
    for (std::int32_t p = pattern.col_start[static_cast<std::size_t>(j)];
         p < pattern.col_start[static_cast<std::size_t>(j) + 1]; ++p) {
      const std::int32_t pi = new_of_old_[static_cast<std::size_t>(pattern.row[static_cast<std::size_t>(p)])];
      const std::int32_t pj = new_of_old_[static_cast<std::size_t>(j)];
      const std::int32_t col = std::min(pi, pj), row = std::max(pi, pj);
      const auto begin = l_row_.begin() + l_start_[static_cast<std::size_t>(col)];
      const auto end = l_row_.begin() + l_start_[static_cast<std::size_t>(col) + 1];
      // Diagonal sits first; the rest is sorted.
      const auto it = row == col ? begin : std::lower_bound(begin + 1, end, row);
      input_to_l_[static_cast<std::size_t>(p)] = static_cast<std::int32_t>(it - l_row_.begin());
      // Input block is A(old_i, old_j) with old_i <= old_j; in L (lower) we need
      // A(row, col) in new numbering, which is the transpose when pi < pj.
      input_transposed_[static_cast<std::size_t>(p)] = pi < pj ? 1 : 0;
    }
  // Every input block lands on its own block of L; the rest is fill, zeroed
  // before each factorisation (the input blocks overwrite theirs).
  {
    Vector<std::uint8_t> covered(l_row_.size(), 0);
    for (std::int32_t q : input_to_l_) covered[static_cast<std::size_t>(q)] = 1;
    fill_positions_.clear();
    for (std::size_t q = 0; q < covered.size(); ++q)
      if (!covered[q]) fill_positions_.push_back(static_cast<std::int32_t>(q));
  }

  border_stride_ = (border + 3) / 4 * 4;
  z_.assign(static_cast<std::size_t>(3 * n) * static_cast<std::size_t>(border_stride_), 0.0);
  // Size the Schur factor now (solve() must not allocate). Its LLT works in
  // place over schur_, so it is made after schur_ has its final storage;
  // factorising an identity also gives it a status.
  schur_llt_.reset();
  schur_.setIdentity(border, border);
  schur_llt_.emplace(schur_);
  schur_.setZero();
  x_perm_.setZero(3 * n);
  border_work_.setZero(border);
}

namespace {

PaddedBlock pad(const Block3& m, bool transpose) {
  PaddedBlock b{};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) b.v[4 * c + r] = transpose ? m(c, r) : m(r, c);
  return b;
}

// y = M x and y = Mᵀ x for a padded block.
Eigen::Vector3d times(const PaddedBlock& m, const Eigen::Vector3d& x) {
  return Eigen::Map<const Eigen::Matrix<double, 4, 3>>(m.v).topRows<3>() * x;
}
Eigen::Vector3d transpose_times(const PaddedBlock& m, const Eigen::Vector3d& x) {
  return Eigen::Map<const Eigen::Matrix<double, 4, 3>>(m.v).topRows<3>().transpose() * x;
}

}  // namespace

bool BlockCholesky::factorize(std::span<const Block3> blocks, Eigen::Ref<const BorderMatrix> border_cols,
                              Eigen::Ref<const Eigen::MatrixXd> border_diag,
                              Eigen::Ref<const Eigen::VectorXd> diag_shift) {
  // Packet stores: `= PaddedBlock{}` compiled to a `rep stos` per block,
  // whose start-up cost was a quarter of this function's time (issue 24).
  for (std::int32_t q : fill_positions_)
    Eigen::Map<Eigen::Matrix<double, 12, 1>, Eigen::Aligned32>(l_[static_cast<std::size_t>(q)].v).setZero();
  for (std::size_t p = 0; p < blocks.size(); ++p)
    l_[static_cast<std::size_t>(input_to_l_[p])] = pad(blocks[p], input_transposed_[p] != 0);
  for (std::int32_t j = 0; j < n_; ++j) {
    PaddedBlock& diag = l_[static_cast<std::size_t>(l_start_[static_cast<std::size_t>(j)])];
    for (int c = 0; c < 3; ++c) diag.v[5 * c] += diag_shift[3 * old_of_new_[static_cast<std::size_t>(j)] + c];
  }

  const BlockKernels& k = *kernels_;
  for (std::int32_t j = 0; j < n_; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const std::int32_t begin = l_start_[uj], end = l_start_[uj + 1];
    for (std::int32_t p = begin; p < end; ++p) work_[static_cast<std::size_t>(l_row_[static_cast<std::size_t>(p)])] = l_[static_cast<std::size_t>(p)];
    // Left-looking update from every column c with a block in row j.
    for (std::int32_t q = row_start_[uj]; q < row_start_[uj + 1]; ++q) {
      const std::int32_t col = row_col_[static_cast<std::size_t>(q)];
      const std::int32_t pos_j = row_pos_[static_cast<std::size_t>(q)];
      const std::int32_t col_end = l_start_[static_cast<std::size_t>(col) + 1];
      k.subtract_products_t(work_.data(), l_.data() + pos_j, l_row_.data() + pos_j, col_end - pos_j,
                            l_[static_cast<std::size_t>(pos_j)]);
    }
    // Diagonal: 3x3 Cholesky (d(r, c) = v[4c + r]).
    const double* d = work_[uj].v;
    const double a00 = d[0];
    if (!(a00 > 0.0)) return false;
    const double l00 = std::sqrt(a00);
    const double l10 = d[1] / l00, l20 = d[2] / l00;
    const double a11 = d[5] - l10 * l10;
    if (!(a11 > 0.0)) return false;
    const double l11 = std::sqrt(a11);
    const double l21 = (d[6] - l20 * l10) / l11;
    const double a22 = d[10] - l20 * l20 - l21 * l21;
    if (!(a22 > 0.0)) return false;
    const double l22 = std::sqrt(a22);
    PaddedBlock l{};
    l.v[0] = l00; l.v[1] = l10; l.v[2] = l20;
    l.v[5] = l11; l.v[6] = l21;
    l.v[10] = l22;
    // Inverse of a lower-triangular 3x3.
    PaddedBlock inv{};
    inv.v[0] = 1.0 / l00;
    inv.v[5] = 1.0 / l11;
    inv.v[10] = 1.0 / l22;
    inv.v[1] = -l10 * inv.v[0] / l11;                  // (1, 0)
    inv.v[6] = -l21 * inv.v[5] / l22;                  // (2, 1)
    inv.v[2] = -(l20 * inv.v[0] + l21 * inv.v[1]) / l22;  // (2, 0)
    l_[static_cast<std::size_t>(begin)] = l;
    inv_diag_[uj] = inv;
    k.products_t(l_.data() + begin + 1, work_.data(), l_row_.data() + begin + 1, end - begin - 1, inv);
  }

  if (border_ == 0) return true;
  // Z = L^-1 P B, row-major by block node, columns padded to border_stride_.
  const auto kp = static_cast<std::size_t>(border_stride_);
  for (std::int32_t i = 0; i < n_; ++i) {
    const auto src = static_cast<Eigen::Index>(3 * old_of_new_[static_cast<std::size_t>(i)]);
    for (int r = 0; r < 3; ++r)
      for (std::int32_t c = 0; c < border_; ++c)
        z_[(3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(r)) * kp + static_cast<std::size_t>(c)] =
            border_cols(src + r, c);
  }
  for (std::int32_t j = 0; j < n_; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    double* zj = z_.data() + 3 * kp * uj;
    k.multiply_panel(zj, border_stride_, inv_diag_[uj]);
    const std::int32_t begin = l_start_[uj] + 1;
    k.subtract_border_products(z_.data(), border_stride_, l_.data() + begin, l_row_.data() + begin,
                               l_start_[uj + 1] - begin, zj);
  }
  schur_ = border_diag;
  schur_.diagonal() += diag_shift.tail(border_);
  schur_.noalias() -= z_map().transpose() * z_map();
  schur_llt_->compute(schur_);
  return schur_llt_->info() == Eigen::Success;
}

void BlockCholesky::solve(Eigen::Ref<Eigen::VectorXd> rhs) {
  // Forward: u = L^-1 P b.
  for (std::int32_t i = 0; i < n_; ++i)
    x_perm_.segment<3>(3 * i) = rhs.segment<3>(3 * old_of_new_[static_cast<std::size_t>(i)]);
  for (std::int32_t j = 0; j < n_; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const Eigen::Vector3d xj = times(inv_diag_[uj], x_perm_.segment<3>(3 * j));
    x_perm_.segment<3>(3 * j) = xj;
    for (std::int32_t p = l_start_[uj] + 1; p < l_start_[uj + 1]; ++p)
      x_perm_.segment<3>(3 * l_row_[static_cast<std::size_t>(p)]) -= times(l_[static_cast<std::size_t>(p)], xj);
  }
  if (border_ > 0) {
    // w = Ls^-1 (h - Zᵀu); δα = Ls^-ᵀ w; then u -= Z δα.
    border_work_ = rhs.tail(border_);
    border_work_.noalias() -= z_map().transpose() * x_perm_;
    schur_llt_->solveInPlace(border_work_);
    x_perm_.noalias() -= z_map() * border_work_;
    rhs.tail(border_) = border_work_;
  }
  // Backward: x = L^-ᵀ u.
  for (std::int32_t j = n_ - 1; j >= 0; --j) {
    const auto uj = static_cast<std::size_t>(j);
    Eigen::Vector3d acc = x_perm_.segment<3>(3 * j);
    for (std::int32_t p = l_start_[uj] + 1; p < l_start_[uj + 1]; ++p)
      acc -= transpose_times(l_[static_cast<std::size_t>(p)], x_perm_.segment<3>(3 * l_row_[static_cast<std::size_t>(p)]));
    x_perm_.segment<3>(3 * j) = transpose_times(inv_diag_[uj], acc);
  }
  for (std::int32_t i = 0; i < n_; ++i)
    rhs.segment<3>(3 * old_of_new_[static_cast<std::size_t>(i)]) = x_perm_.segment<3>(3 * i);
}

std::size_t BlockCholesky::memory_bytes() const {
  return sizeof(PaddedBlock) * (l_.size() + inv_diag_.size() + work_.size()) +
         sizeof(std::int32_t) * (new_of_old_.size() + old_of_new_.size() + input_to_l_.size() +
                                 fill_positions_.size() + l_start_.size() + l_row_.size() +
                                 row_start_.size() + row_col_.size() + row_pos_.size()) +
         input_transposed_.size() +
         sizeof(double) * (z_.size() + static_cast<std::size_t>(schur_.size() + x_perm_.size() +
                                                                border_work_.size()));
}

}  // namespace shellik::detail
