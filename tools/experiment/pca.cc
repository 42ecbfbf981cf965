#include "tools/experiment/pca.h"

#include "Eigen/Dense"
#include "fmt/format.h"

namespace fedec::experiment {
namespace {

StatusOr<Eigen::MatrixXd> ToMatrix(const std::vector<std::vector<float>>& rows, size_t dim) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(dim));
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != dim) {
      return InvalidArgumentError(
          fmt::format("PCA: point {} has {} coordinates, expected {}", i, rows[i].size(), dim));
    }
    for (size_t j = 0; j < dim; ++j) m(i, j) = rows[i][j];
  }
  return m;
}

}  // namespace

StatusOr<Projection2d> Pca2d(const std::vector<std::vector<float>>& fit,
                             const std::vector<std::vector<float>>& points) {
  if (fit.empty()) return InvalidArgumentError("PCA of no points");
  const size_t dim = fit.front().size();
  if (dim < 2) return InvalidArgumentError(fmt::format("PCA to 2-D of {}-D points", dim));
  ASSIGN_OR_RETURN(Eigen::MatrixXd x, ToMatrix(fit, dim));
  ASSIGN_OR_RETURN(Eigen::MatrixXd y, ToMatrix(points, dim));
  const Eigen::RowVectorXd mean = x.colwise().mean();
  x.rowwise() -= mean;
  y.rowwise() -= mean;
  const double n = static_cast<double>(std::max<size_t>(1, fit.size() - 1));
  const Eigen::MatrixXd covariance = x.transpose() * x / n;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
  // Eigenvalues come ascending: the last two columns are the leading axes.
  Eigen::MatrixXd axes(dim, 2);
  const Eigen::Index last = static_cast<Eigen::Index>(dim) - 1;
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd axis = solver.eigenvectors().col(last - k);
    Eigen::Index arg = 0;
    axis.cwiseAbs().maxCoeff(&arg);
    if (axis(arg) < 0) axis = -axis;
    axes.col(k) = axis;
  }
  const Eigen::MatrixXd projected = y * axes;
  Projection2d p;
  for (Eigen::Index i = 0; i < projected.rows(); ++i) {
    p.points.push_back({projected(i, 0), projected(i, 1)});
  }
  const double total = solver.eigenvalues().sum();
  if (total > 0) {
    p.explained_variance_ratio = {solver.eigenvalues()(last) / total,
                                  solver.eigenvalues()(last - 1) / total};
  }
  return p;
}

}  // namespace fedec::experiment
