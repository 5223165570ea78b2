// gyrodemo bench's C++ floor: the Pinocchio calls of one unlogged batched physics step
// (crba in the world convention, the nonlinear effects of the arm without gravity, the end
// effector's placement), timed in C++ over the states a run visits, with no Python between.
//
// Reads on stdin (whitespace-separated numbers, see gyrodemo/native_floor.py):
//   nv, then per joint: kind (0 RX 1 RY 2 RZ 3 revolute unaligned 4 PX 5 PY 6 PZ
//   7 prismatic unaligned), axis (3), joint placement rotation (9, by rows) and translation
//   (3), mass, lever (3), inertia about the centre of mass (9, by rows), armature;
//   the frame: parent joint, rotation (9), translation (3); gravity (3);
//   repeats, states, then each state's q (nv) and v (nv).
// Writes one line per repeat, the mean microseconds per step of that repeat, then a line
// "check" with, at the first state, M (upper triangle, by rows), the nonlinear effects
// without gravity and the end effector's position: the caller checks the arm is its own.
#include <chrono>
#include <iostream>
#include <vector>

#include "pinocchio/multibody.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/rnea.hpp"

namespace pin = pinocchio;

static Eigen::Matrix3d read_rotation(std::istream &in) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in >> R(r, c);
  return R;
}

static Eigen::Vector3d read_vector(std::istream &in) {
  Eigen::Vector3d v;
  in >> v[0] >> v[1] >> v[2];
  return v;
}

int main() {
  std::istream &in = std::cin;
  int nv = 0;
  in >> nv;
  pin::Model model;
  pin::JointIndex parent = 0;
  Eigen::VectorXd armature(nv);
  for (int i = 0; i < nv; ++i) {
    int kind = 0;
    in >> kind;
    const Eigen::Vector3d axis = read_vector(in);
    const Eigen::Matrix3d R = read_rotation(in);
    const Eigen::Vector3d p = read_vector(in);
    double mass = 0.0;
    in >> mass;
    const Eigen::Vector3d lever = read_vector(in);
    const Eigen::Matrix3d I = read_rotation(in);
    in >> armature[i];
    const pin::SE3 placement(R, p);
    const std::string name = "j" + std::to_string(i);
    switch (kind) {
      case 0: parent = model.addJoint(parent, pin::JointModelRX(), placement, name); break;
      case 1: parent = model.addJoint(parent, pin::JointModelRY(), placement, name); break;
      case 2: parent = model.addJoint(parent, pin::JointModelRZ(), placement, name); break;
      case 3:
        parent = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), placement, name);
        break;
      case 4: parent = model.addJoint(parent, pin::JointModelPX(), placement, name); break;
      case 5: parent = model.addJoint(parent, pin::JointModelPY(), placement, name); break;
      case 6: parent = model.addJoint(parent, pin::JointModelPZ(), placement, name); break;
      default:
        parent = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), placement, name);
    }
    model.appendBodyToJoint(parent, pin::Inertia(mass, lever, I), pin::SE3::Identity());
  }
  model.armature = armature;
  int frame_parent = 0;
  in >> frame_parent;
  const Eigen::Matrix3d fR = read_rotation(in);
  const Eigen::Vector3d fp = read_vector(in);
  const pin::FrameIndex fid = model.addFrame(pin::Frame(
      "tip", static_cast<pin::JointIndex>(frame_parent), 0, pin::SE3(fR, fp), pin::OP_FRAME));
  model.gravity.linear(read_vector(in));
  pin::Model free_model = model;
  free_model.gravity.setZero();
  pin::Data data(model), free_data(free_model);
  int repeats = 0, count = 0;
  in >> repeats >> count;
  std::vector<Eigen::VectorXd> qs(count, Eigen::VectorXd(nv)), vs(count, Eigen::VectorXd(nv));
  for (int k = 0; k < count; ++k) {
    for (int i = 0; i < nv; ++i) in >> qs[k][i];
    for (int i = 0; i < nv; ++i) in >> vs[k][i];
  }
  if (!in) {
    std::cerr << "floor: malformed input\n";
    return 2;
  }
  double sink = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < count; ++k) {
      pin::crba(model, data, qs[k], pin::Convention::WORLD);
      pin::nonLinearEffects(free_model, free_data, qs[k], vs[k]);
      pin::updateFramePlacement(model, data, fid);
      sink += free_data.nle[0] + data.oMf[fid].translation()[0];
    }
    const auto end = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(end - start).count();
    std::cout << us / count << "\n";
  }
  if (count > 0) {
    pin::crba(model, data, qs[0], pin::Convention::WORLD);
    pin::nonLinearEffects(free_model, free_data, qs[0], vs[0]);
    pin::updateFramePlacement(model, data, fid);
    std::cout.precision(17);
    std::cout << "check";
    for (int r = 0; r < nv; ++r)
      for (int c = r; c < nv; ++c) std::cout << " " << data.M(r, c);
    for (int i = 0; i < nv; ++i) std::cout << " " << free_data.nle[i];
    for (int i = 0; i < 3; ++i) std::cout << " " << data.oMf[fid].translation()[i];
    std::cout << "\n";
  }
  return sink == sink ? 0 : 3;  // (uses the sums, so the timed calls are not optimised out)
}
