#pragma once
// A learned pose prior (the paper's §3.2.3, after Barbič 2004 and Liu 2006): the joint angles of
// full-marker fits lie near a low-dimensional subspace, found by principal component analysis. Pose
// fitting with a reduced marker set then pulls every DOF toward the subspace with soft springs (the
// paper's "internal stiffness"), so that what the few markers leave open comes from how the body moved
// when all markers were seen. `hdm prior build FITS... -o prior.toml` makes one; `--prior prior.toml`
// uses it (FitOptions::subspace).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "hdm/model/pose_track.h"

namespace hdm {

struct PoseSubspace {
  std::vector<std::string> dof_names;  // the DOF of the fits it was built from, in their order
  Eigen::VectorXd mean_rad;            // per DOF
  Eigen::MatrixXd components;          // DOF x k, orthonormal columns, largest variance first
  Eigen::VectorXd variances_rad2;      // k: the variance along each component
  double total_variance_rad2 = 0.0;    // of all DOF
  int frames = 0;                      // poses it was built from
  std::vector<std::string> sources;    // the fits' files

  [[nodiscard]] int dimension() const { return static_cast<int>(components.cols()); }
  [[nodiscard]] double explained_fraction() const {
    return total_variance_rad2 > 0 ? variances_rad2.sum() / total_variance_rad2 : 1.0;
  }
  // The point of the subspace nearest to q (rad, dof_names' order): mean + U Uᵀ (q - mean).
  [[nodiscard]] Eigen::VectorXd project(const Eigen::VectorXd& q) const;
};

struct PoseSubspaceOptions {
  double variance_fraction = 0.95;  // keep the fewest components that explain this much of the variance
  int components = 0;               // > 0: exactly this many (beats variance_fraction)
};

// PCA of the poses' DOF angles (every pose of every track, tracks of the same model). Throws hdm::Error
// for no poses, tracks of different DOF counts, non-finite angles, or options out of range.
PoseSubspace build_pose_subspace(const std::vector<PoseTrack>& tracks, const std::vector<std::string>& dof_names,
                                 const PoseSubspaceOptions& options = {}, const std::vector<std::string>& sources = {});
// The same from a subset of one track's poses (`use[i]` true for the poses to learn from).
PoseSubspace build_pose_subspace(const PoseTrack& track, const std::vector<bool>& use, const std::vector<std::string>& dof_names,
                                 const PoseSubspaceOptions& options = {});

// The prior file (TOML, docs/experiments.md): [prior] with dofs, mean_rad, variances_rad2, and one
// [[component]] per principal direction.
std::string format_pose_subspace(const PoseSubspace& subspace);
void write_pose_subspace(const std::string& path, const PoseSubspace& subspace);
// Throws hdm::Error naming the file and key for a malformed prior.
PoseSubspace read_pose_subspace(const std::string& path);

}  // namespace hdm
