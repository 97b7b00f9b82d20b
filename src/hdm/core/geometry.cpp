#include "hdm/core/geometry.h"

#include <Eigen/SVD>

namespace hdm {

RigidTransform fit_rigid_transform(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  RigidTransform out;
  const std::size_t n = std::min(from.size(), to.size());
  if (n == 0) return out;
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ca += from[i];
    cb += to[i];
  }
  ca /= static_cast<double>(n);
  cb /= static_cast<double>(n);
  out.t = cb - ca;
  if (n < 3) return out;
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) H += (from[i] - ca) * (to[i] - cb).transpose();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-12 * std::max(1.0, svd.singularValues()(0))) return out;  // collinear
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1.0;
  out.R = svd.matrixV() * D * svd.matrixU().transpose();
  out.t = cb - out.R * ca;
  return out;
}

}  // namespace hdm
