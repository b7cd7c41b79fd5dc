#include "train/iteration_dump.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/npy.hpp"

namespace gpsplace::host {

namespace {

class DumpDir {
 public:
  explicit DumpDir(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    std::filesystem::create_directories(path_, ec);
    if (ec) throw std::runtime_error(path_ + ": cannot create dump directory: " + ec.message());
  }
  void check(bool ok, const std::string& error) const {
    if (!ok) throw std::runtime_error(error);
  }
  std::string file(const std::string& name) const { return path_ + "/" + name + ".npy"; }

  void matrices(const std::string& name, const std::vector<Eigen::MatrixXd>& m) const {
    std::string e;
    check(io::write_npy_stack(file(name), m, &e), e);
  }
  void vectors(const std::string& name, const std::vector<Eigen::VectorXd>& v) const {
    Eigen::MatrixXd rows(static_cast<Eigen::Index>(v.size()), v.empty() ? 0 : v[0].size());
    for (size_t i = 0; i < v.size(); ++i) rows.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
    std::string e;
    check(io::write_npy_matrix(file(name), rows, &e), e);
  }
  void vector(const std::string& name, const Eigen::VectorXd& v) const {
    std::string e;
    check(io::write_npy_vector(file(name), v, &e), e);
  }
  void matrix(const std::string& name, const Eigen::MatrixXd& m) const {
    std::string e;
    check(io::write_npy_matrix(file(name), m, &e), e);
  }
  void scalar(const std::string& name, double v) const {
    std::string e;
    check(io::write_npy_scalar(file(name), v, &e), e);
  }

 private:
  std::string path_;
};

void write_policy(const DumpDir& d, const std::string& prefix, const gps::LinearGaussianPolicy& p) {
  d.matrices(prefix + "K", p.K);
  d.vectors(prefix + "k", p.k);
  d.matrices(prefix + "pol_covar", p.pol_covar);
}

}  // namespace

void write_iteration_dump(const std::string& dir, int iteration, int condition,
                          const ConditionIterationData& data) {
  char sub[64];
  std::snprintf(sub, sizeof sub, "/itr_%03d/cond_%d", iteration, condition);
  const DumpDir d(dir + sub);
  d.matrices("X", data.samples.X);
  d.matrices("U", data.samples.U);
  d.matrices("Fm", data.dynamics.Fm);
  d.vectors("fv", data.dynamics.fv);
  d.matrices("dyn_covar", data.dynamics.dyn_covar);
  if (!data.prior_per_step.empty()) {
    std::vector<Eigen::VectorXd> mu0;
    std::vector<Eigen::MatrixXd> phi;
    Eigen::VectorXd m(static_cast<Eigen::Index>(data.prior_per_step.size()));
    Eigen::VectorXd n0(m.size());
    for (size_t t = 0; t < data.prior_per_step.size(); ++t) {
      mu0.push_back(data.prior_per_step[t].mu0);
      phi.push_back(data.prior_per_step[t].Phi);
      m[static_cast<Eigen::Index>(t)] = data.prior_per_step[t].m;
      n0[static_cast<Eigen::Index>(t)] = data.prior_per_step[t].n0;
    }
    d.vectors("prior_mu0", mu0);
    d.matrices("prior_Phi", phi);
    d.vector("prior_m", m);
    d.vector("prior_n0", n0);
  }
  d.matrices("Cm", data.cost.Cm);
  d.vectors("cv", data.cost.cv);
  d.vector("cc", data.cost.cc);
  d.vector("x0mu", data.dynamics.x0mu);
  d.matrix("x0sigma", data.dynamics.x0sigma);
  write_policy(d, "prev_", data.previous);
  write_policy(d, "", data.next);
  d.scalar("eta", data.eta);
  d.scalar("kl_epsilon", data.kl_step);
  d.scalar("kl", data.kl);
}

}  // namespace gpsplace::host
