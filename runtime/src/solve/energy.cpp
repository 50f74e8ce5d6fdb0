#include "shellik/energy.h"

#include <vector>

#include "shell_terms.h"
#include "shellik/allocator.h"

namespace shellik {

ShellEnergy shell_energy(const ShellModel& model, std::span<const Vec3> x,
                         std::span<const double> alpha, double lambda, double mu) {
  ShellEnergy energy;
  for (std::int32_t e = 0; e < model.edge_count(); ++e) {
    const double r = detail::stretch_residual(model, e, x, alpha, lambda, nullptr, nullptr);
    energy.stretch += r * r;
  }
  const auto bend_count = static_cast<std::int32_t>(model.bend_edges().size());
  for (std::int32_t t = 0; t < bend_count; ++t) {
    const double r = detail::bend_residual(model, t, x, alpha, mu, nullptr, nullptr);
    energy.bend += r * r;
  }
  return energy;
}

void shell_residuals(const ShellModel& model, std::span<const Vec3> x,
                     std::span<const double> alpha, double lambda, double mu,
                     Eigen::VectorXd* residuals, Eigen::SparseMatrix<double>* jacobian) {
  const std::int32_t edge_count = model.edge_count();
  const auto bend_count = static_cast<std::int32_t>(model.bend_edges().size());
  const std::int32_t k = model.example_count();
  const std::int32_t columns = 3 * model.vertex_count() + k;
  residuals->resize(edge_count + bend_count);
  Vector<Eigen::Triplet<double>> entries;
  Vector<double> coeff(static_cast<std::size_t>(k));
  Vec3 g[4];
  const auto edges = model.topology().edges();
  auto add_row = [&](std::int32_t row, const std::int32_t* verts, int count) {
    for (int a = 0; a < count; ++a)
      for (int c = 0; c < 3; ++c) entries.emplace_back(row, 3 * verts[a] + c, g[a][c]);
    // α columns exist only when α is an input of the residual.
    if (!alpha.empty())
      for (std::int32_t i = 0; i < k; ++i)
        entries.emplace_back(row, 3 * model.vertex_count() + i, coeff[static_cast<std::size_t>(i)]);
  };
  for (std::int32_t e = 0; e < edge_count; ++e) {
    (*residuals)[e] = detail::stretch_residual(model, e, x, alpha, lambda, g, coeff.data());
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const std::int32_t verts[2] = {s.p1, s.p2};
    if (jacobian) add_row(e, verts, 2);
  }
  for (std::int32_t t = 0; t < bend_count; ++t) {
    (*residuals)[edge_count + t] = detail::bend_residual(model, t, x, alpha, mu, g, coeff.data());
    const EdgeStencil& s = edges[static_cast<std::size_t>(model.bend_edges()[static_cast<std::size_t>(t)])];
    const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
    if (jacobian) add_row(edge_count + t, verts, 4);
  }
  if (jacobian) {
    jacobian->resize(edge_count + bend_count, columns);
    jacobian->setFromTriplets(entries.begin(), entries.end());
  }
}

}  // namespace shellik
