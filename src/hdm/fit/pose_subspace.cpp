#include "hdm/fit/pose_subspace.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/toml_reader_internal.h"
#include "hdm/core/version.h"

namespace hdm {

Eigen::VectorXd PoseSubspace::project(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd d = q - mean_rad;
  return mean_rad + components * (components.transpose() * d);
}

namespace {

PoseSubspace pca(const Eigen::MatrixXd& X, const std::vector<std::string>& names, const PoseSubspaceOptions& o) {
  if (!(o.variance_fraction > 0.0 && o.variance_fraction <= 1.0)) fail("pose prior: the variance fraction {} is not in (0, 1]", o.variance_fraction);
  const auto n = X.cols();
  if (o.components < 0 || o.components > n) fail("pose prior: {} components asked for {} DOF", o.components, n);
  if (X.rows() < 2) fail("pose prior: {} pose(s); the prior needs at least 2 fitted frames", X.rows());
  if (!X.allFinite()) fail("pose prior: the fits hold non-finite angles");
  PoseSubspace s;
  s.dof_names = names;
  s.frames = static_cast<int>(X.rows());
  s.mean_rad = X.colwise().mean().transpose();
  const Eigen::MatrixXd D = X.rowwise() - s.mean_rad.transpose();
  const Eigen::MatrixXd C = (D.transpose() * D) / static_cast<double>(X.rows() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  // Eigen gives ascending eigenvalues: largest first here.
  const Eigen::VectorXd values = eig.eigenvalues().reverse().cwiseMax(0.0);
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  s.total_variance_rad2 = values.sum();
  int k = o.components;
  if (k == 0) {
    double sum = 0.0;
    k = 0;
    while (k < n && (s.total_variance_rad2 <= 0 || sum < o.variance_fraction * s.total_variance_rad2)) sum += values[k++];
    k = std::max(k, 1);
  }
  s.components = vectors.leftCols(k);
  s.variances_rad2 = values.head(k);
  // A sign that does not depend on the solver: each component's largest entry positive.
  for (int c = 0; c < k; ++c) {
    Eigen::Index at = 0;
    s.components.col(c).cwiseAbs().maxCoeff(&at);
    if (s.components(at, c) < 0) s.components.col(c) *= -1.0;
  }
  return s;
}

}  // namespace

PoseSubspace build_pose_subspace(const std::vector<PoseTrack>& tracks, const std::vector<std::string>& names, const PoseSubspaceOptions& o,
                                 const std::vector<std::string>& sources) {
  std::size_t rows = 0;
  for (const PoseTrack& t : tracks) rows += t.poses.size();
  if (rows == 0) fail("pose prior: no fitted poses to learn from");
  const auto n = static_cast<Eigen::Index>(names.size());
  Eigen::MatrixXd X(static_cast<Eigen::Index>(rows), n);
  Eigen::Index r = 0;
  for (std::size_t t = 0; t < tracks.size(); ++t)
    for (const Pose& p : tracks[t].poses) {
      if (p.q.size() != n)
        fail("pose prior: {} has poses of {} DOF, the others {}: build a prior from fits of one model", t < sources.size() ? sources[t] : "a fit",
             p.q.size(), n);
      X.row(r++) = p.q.transpose();
    }
  PoseSubspace s = pca(X, names, o);
  s.sources = sources;
  return s;
}

PoseSubspace build_pose_subspace(const PoseTrack& track, const std::vector<bool>& use, const std::vector<std::string>& names,
                                 const PoseSubspaceOptions& o) {
  if (use.size() != track.poses.size()) fail("pose prior: {} flags for {} poses", use.size(), track.poses.size());
  const auto rows = std::count(use.begin(), use.end(), true);
  Eigen::MatrixXd X(rows, static_cast<Eigen::Index>(names.size()));
  Eigen::Index r = 0;
  for (std::size_t i = 0; i < use.size(); ++i)
    if (use[i]) X.row(r++) = track.poses[i].q.transpose();
  return pca(X, names, o);
}

namespace {

std::string number_list(const Eigen::VectorXd& v) {
  std::string s(1, '[');
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.17g}", i ? ", " : "", v[i]);
  s += ']';
  return s;
}

std::string quoted(const std::string& s) {
  std::string q(1, '"');
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  q += '"';
  return q;
}

}  // namespace

std::string format_pose_subspace(const PoseSubspace& s) {
  std::string out = fmt::format("# hdm pose prior: the principal components of fitted joint angles (rad), hdm {}\n", kVersion);
  out += "# Pose fitting with --prior pulls every DOF toward mean + U U^T (q - mean) (docs/experiments.md).\n";
  out += "[prior]\n";
  out += "format = \"hdm-pose-prior\"\nversion = 1\n";
  out += fmt::format("frames = {}\n", s.frames);
  out += fmt::format("explained_fraction = {:.6f}\n", s.explained_fraction());
  out += fmt::format("total_variance_rad2 = {:.17g}\n", s.total_variance_rad2);
  out += "sources = [";
  for (std::size_t i = 0; i < s.sources.size(); ++i) {
    if (i) out += ", ";
    out += quoted(s.sources[i]);
  }
  out += "]\ndofs = [";
  for (std::size_t i = 0; i < s.dof_names.size(); ++i) {
    if (i) out += ", ";
    out += quoted(s.dof_names[i]);
  }
  out += "]\n";
  out += fmt::format("mean_rad = {}\n", number_list(s.mean_rad));
  out += fmt::format("variances_rad2 = {}\n", number_list(s.variances_rad2));
  for (int c = 0; c < s.dimension(); ++c) out += fmt::format("\n[[component]]\nvalues = {}\n", number_list(s.components.col(c)));
  return out;
}

void write_pose_subspace(const std::string& path, const PoseSubspace& s) { write_text_file(path, format_pose_subspace(s)); }

namespace {

Eigen::VectorXd read_numbers(const toml::array* a, const tomlio::TableReader& r, std::string_view key) {
  if (!a) r.fail_key(key, "missing: a list of numbers");
  Eigen::VectorXd v(static_cast<Eigen::Index>(a->size()));
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto x = (*a)[i].value<double>();
    if (!x || !std::isfinite(*x)) r.fail_key(key, fmt::format("entry {} is not a finite number", i + 1));
    v[static_cast<Eigen::Index>(i)] = *x;
  }
  return v;
}

std::vector<std::string> read_strings(const toml::array* a, const tomlio::TableReader& r, std::string_view key) {
  std::vector<std::string> v;
  if (!a) return v;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto s = (*a)[i].value<std::string>();
    if (!s) r.fail_key(key, fmt::format("entry {} is not a string", i + 1));
    v.push_back(*s);
  }
  return v;
}

}  // namespace

PoseSubspace read_pose_subspace(const std::string& path) {
  const toml::table doc = tomlio::parse_file(path);
  tomlio::TableReader top(doc, path, "pose prior");
  const toml::table* prior = top.table("prior");
  if (!prior) fail("{}: no [prior] table; is it a pose prior written by hdm prior build?", path);
  tomlio::TableReader r(*prior, path, "[prior]");
  if (r.required_string("format") != "hdm-pose-prior") r.fail_key("format", "is not \"hdm-pose-prior\"");
  if (r.integer("version").value_or(0) != 1) r.fail_key("version", "this hdm reads version 1");
  PoseSubspace s;
  s.frames = static_cast<int>(r.integer("frames").value_or(0));
  (void)r.number("explained_fraction");
  s.total_variance_rad2 = r.number("total_variance_rad2").value_or(0.0);
  s.sources = read_strings(r.array("sources"), r, "sources");
  s.dof_names = read_strings(r.array("dofs"), r, "dofs");
  if (s.dof_names.empty()) r.fail_key("dofs", "missing or empty: the DOF names");
  s.mean_rad = read_numbers(r.array("mean_rad"), r, "mean_rad");
  s.variances_rad2 = read_numbers(r.array("variances_rad2"), r, "variances_rad2");
  r.finish();
  const auto n = static_cast<Eigen::Index>(s.dof_names.size());
  if (s.mean_rad.size() != n) r.fail_key("mean_rad", fmt::format("has {} values for {} DOF", s.mean_rad.size(), n));
  const toml::array* comps = top.array("component");
  top.finish();
  const std::size_t k = comps ? comps->size() : 0;
  if (k == 0) fail("{}: no [[component]]; a prior has at least one", path);
  if (static_cast<Eigen::Index>(k) != s.variances_rad2.size())
    fail("{}: {} [[component]] tables but {} variances_rad2", path, k, s.variances_rad2.size());
  s.components.resize(n, static_cast<Eigen::Index>(k));
  for (std::size_t c = 0; c < k; ++c) {
    const toml::table* t = (*comps)[c].as_table();
    if (!t) fail("{}: [[component]] {} is not a table", path, c + 1);
    tomlio::TableReader cr(*t, path, fmt::format("[[component]] {}", c + 1));
    const Eigen::VectorXd v = read_numbers(cr.array("values"), cr, "values");
    cr.finish();
    if (v.size() != n) cr.fail_key("values", fmt::format("has {} values for {} DOF", v.size(), n));
    if (std::abs(v.norm() - 1.0) > 1e-6) cr.fail_key("values", fmt::format("is not a unit vector (norm {:.6g})", v.norm()));
    s.components.col(static_cast<Eigen::Index>(c)) = v;
  }
  const Eigen::MatrixXd gram = s.components.transpose() * s.components;
  if ((gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff() > 1e-6)
    fail("{}: the components are not orthonormal", path);
  return s;
}

}  // namespace hdm
