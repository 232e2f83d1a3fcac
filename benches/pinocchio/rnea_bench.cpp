// Pinocchio's native rnea plus the base wrench, crba (the joint-space mass matrix) and aba
// (forward dynamics), timed on the same robot files as the generated code. Before timing, every
// result is checked against the committed reference data (which the Rust tests check against the
// generated code to 1e-14): rnea's base wrench and torques directly, crba and aba through
// M qdd + nle = tau and M aba(q, qd, tau) + nle = tau.
//
//   rnea_bench model.txt fixture.csv [--rnea-only]
//
// Prints: rnea_ns max_relative_difference crba_ns aba_ns ("-" for crba and aba with --rnea-only)
//
// All three are timed the same way: the same 64 states cycled, 2e6 calls, best of 7, a result
// folded into a sink. crba is timed as Pinocchio users call it, `crba(model, data, q)`, which
// fills only the upper triangle of data.M (nothing copies it to the lower one). aba gets
// tau = rnea(q, qd, qdd), computed once per state before timing, so its accelerations are the
// fixture's.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Robot {
  pinocchio::Model model;
  Eigen::Matrix3d sensor_rotation;
  Eigen::Vector3d sensor_origin;
  double base_mass = 0;
  Eigen::Vector3d base_com = Eigen::Vector3d::Zero();
};

Robot load_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Robot robot;
  Eigen::Vector3d g;
  in >> g[0] >> g[1] >> g[2];
  for (int i = 0; i < 9; ++i) in >> robot.sensor_rotation(i / 3, i % 3);
  in >> robot.sensor_origin[0] >> robot.sensor_origin[1] >> robot.sensor_origin[2];
  in >> robot.base_mass >> robot.base_com[0] >> robot.base_com[1] >> robot.base_com[2];
  int dof = 0;
  in >> dof;
  robot.model.gravity.linear(g);
  pinocchio::JointIndex parent = 0;
  for (int j = 0; j < dof; ++j) {
    std::string kind;
    Eigen::Matrix3d r;
    Eigen::Vector3d p, com;
    double mass, xx, yy, zz, xy, xz, yz;
    in >> kind;
    for (int i = 0; i < 9; ++i) in >> r(i / 3, i % 3);
    in >> p[0] >> p[1] >> p[2] >> mass >> com[0] >> com[1] >> com[2] >> xx >> yy >> zz >> xy >> xz >> yz;
    Eigen::Matrix3d inertia;
    inertia << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    const std::string name = "joint" + std::to_string(j + 1);
    pinocchio::JointIndex id =
        kind == "P" ? robot.model.addJoint(parent, pinocchio::JointModelPZ(), pinocchio::SE3(r, p), name)
                    : robot.model.addJoint(parent, pinocchio::JointModelRZ(), pinocchio::SE3(r, p), name);
    robot.model.appendBodyToJoint(id, pinocchio::Inertia(mass, com, inertia), pinocchio::SE3::Identity());
    parent = id;
  }
  if (!in) throw std::runtime_error("malformed model " + path);
  return robot;
}

// Force and moment the robot exerts on the sensor, in {S}, about its origin.
inline void base_wrench(const Robot& robot, const pinocchio::Data& data, Eigen::Vector3d& force,
                        Eigen::Vector3d& moment) {
  // data.f[1]: what the base exerts on link 1, in joint 1's frame; liMi[1] places it in {0}.
  const pinocchio::Force f1 = data.liMi[1].act(data.f[1]);
  const Eigen::Vector3d g = robot.model.gravity.linear();
  Eigen::Vector3d f0 = -f1.linear() + robot.base_mass * g;
  Eigen::Vector3d m0 = -f1.angular() + robot.base_com.cross(robot.base_mass * g);
  force.noalias() = robot.sensor_rotation.transpose() * f0;
  moment.noalias() = robot.sensor_rotation.transpose() * (m0 - robot.sensor_origin.cross(f0));
}

struct Row {
  Eigen::VectorXd q, qd, qdd, wrench, tau;
  Eigen::VectorXd rnea_tau;  // aba's input: rnea(q, qd, qdd), filled in main
};

std::vector<Row> load_fixture(const std::string& path, int n) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  auto column = [&](const std::string& name) {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("no column " + name);
    return static_cast<size_t>(it - header.begin());
  };
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) v.push_back(std::stod(x));
    Row row{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(6), Eigen::VectorXd(n),
            Eigen::VectorXd(n)};
    for (int i = 0; i < n; ++i) {
      row.q[i] = v[column("q" + std::to_string(i + 1))];
      row.qd[i] = v[column("qd" + std::to_string(i + 1))];
      row.qdd[i] = v[column("qdd" + std::to_string(i + 1))];
      row.tau[i] = v[column("pin_tau" + std::to_string(i + 1))];
    }
    const char* keys[] = {"fx", "fy", "fz", "tx", "ty", "tz"};
    for (int k = 0; k < 6; ++k) row.wrench[k] = v[column(std::string("pin_") + keys[k])];
    rows.push_back(row);
  }
  return rows;
}

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-9, b.cwiseAbs().maxCoeff());
}

// Best of 7 runs of 2e6 calls over the first 64 states, ns per call. `call` folds a result into
// the sink so that nothing is dead code.
template <typename Call>
double time_calls(const std::vector<Row>& rows, double& sink, Call call) {
  const size_t states = std::min<size_t>(64, rows.size());
  const long calls = 2000000;
  double best = 1e300;
  for (int repeat = 0; repeat < 7; ++repeat) {
    auto start = std::chrono::steady_clock::now();
    for (long i = 0; i < calls; ++i) sink += call(rows[i % states]);
    auto ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
    best = std::min(best, ns / calls);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const bool rnea_only = argc == 4 && std::string(argv[3]) == "--rnea-only";
  if (argc != 3 && !rnea_only) {
    std::cerr << "usage: rnea_bench model.txt fixture.csv [--rnea-only]\n";
    return 2;
  }
  try {
    Robot robot = load_model(argv[1]);
    pinocchio::Data data(robot.model);
    const int n = robot.model.nv;
    std::vector<Row> rows = load_fixture(argv[2], n);
    double worst = 0;
    Eigen::Vector3d force, moment;
    for (const Row& row : rows) {
      pinocchio::rnea(robot.model, data, row.q, row.qd, row.qdd);
      base_wrench(robot, data, force, moment);
      Eigen::VectorXd w(6);
      w << force, moment;
      worst = std::max({worst, relative(w.head<3>(), row.wrench.head<3>()), relative(w.tail<3>(), row.wrench.tail<3>()),
                        relative(data.tau, row.tau)});
    }
    // Joint-space dynamics: aba's torques are rnea's, once per state; M (crba's upper triangle
    // mirrored, for the check only) and nle = rnea(q, qd, 0) give back the reference torques.
    if (!rnea_only) {
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
      for (Row& row : rows) {
        row.rnea_tau = pinocchio::rnea(robot.model, data, row.q, row.qd, row.qdd);
        const Eigen::VectorXd nle = pinocchio::rnea(robot.model, data, row.q, row.qd, zero);
        pinocchio::crba(robot.model, data, row.q);
        Eigen::MatrixXd m = data.M;
        m.triangularView<Eigen::StrictlyLower>() = data.M.transpose();
        pinocchio::aba(robot.model, data, row.q, row.qd, row.rnea_tau);
        const Eigen::VectorXd mqdd = m * row.qdd + nle, maba = m * data.ddq + nle;
        worst = std::max({worst, relative(mqdd, row.tau), relative(maba, row.tau)});
      }
    }
    if (worst > 1e-9) {
      std::cerr << "Pinocchio's results differ from the reference by " << worst << " of scale\n";
      return 1;
    }
    double sink = 0;
    const double rnea_ns = time_calls(rows, sink, [&](const Row& row) {
      pinocchio::rnea(robot.model, data, row.q, row.qd, row.qdd);
      base_wrench(robot, data, force, moment);
      return force[0] + data.tau[0];
    });
    std::cout << rnea_ns << " " << worst;
    if (rnea_only) {
      std::cout << " - -";
    } else {
      const double crba_ns = time_calls(rows, sink, [&](const Row& row) {
        pinocchio::crba(robot.model, data, row.q);
        return data.M(0, n - 1);
      });
      const double aba_ns = time_calls(rows, sink, [&](const Row& row) {
        pinocchio::aba(robot.model, data, row.q, row.qd, row.rnea_tau);
        return data.ddq[0];
      });
      std::cout << " " << crba_ns << " " << aba_ns;
    }
    std::cout << " " << (sink == 12345.678 ? "!" : "") << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
