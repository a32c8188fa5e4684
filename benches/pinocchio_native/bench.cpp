// Pinocchio's side of benches/compare_pinocchio_native.py: the rbd algorithms of
// benches/examples/rbd_timing.rs, timed the same way (median over `reps` batches of the mean time
// per call over the same states), on a model Pinocchio built from the URDF and saved
// (Model::saveToBinary) by the driver. Compiled by the driver with -O3 -march=native against the
// headers only: PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION is not defined, so every algorithm is
// instantiated here, for this machine, and no libpinocchio is linked.
//
//   bench MODEL.bin STATES FRAME REPS  ->  one JSON line: times (µs) and checksums
//
// For CRBA and ABA both conventions are timed and the faster one is reported (Pinocchio's
// WORLD variants are its fastest); the checksums are the outputs summed over the states.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
// Model::loadFromBinary: the serialization of the model's parts only (pinocchio/serialization.hpp
// also brings in the constraints, whose headers g++ 12 rejects).
#include <boost/version.hpp>
  #include <boost/asio/streambuf.hpp>
  #include <boost/asio/streambuf.hpp>
#include <boost/archive/basic_archive.hpp>
#include <boost/archive/text_oarchive.hpp>
#include <boost/archive/text_iarchive.hpp>
#include <boost/archive/xml_iarchive.hpp>
#include <boost/archive/xml_oarchive.hpp>
#include <boost/archive/binary_iarchive.hpp>
#include <boost/archive/binary_oarchive.hpp>
#include <boost/serialization/base_object.hpp>
#include <boost/serialization/nvp.hpp>
#include <boost/serialization/array_wrapper.hpp>
#include <boost/serialization/split_free.hpp>
#include <boost/serialization/throw_exception.hpp>
#include <boost/serialization/array.hpp>
#include <boost/serialization/vector.hpp>
#include <boost/serialization/map.hpp>
#include <boost/serialization/set.hpp>
#include <boost/serialization/variant.hpp>
#include <boost/serialization/utility.hpp>
#include <boost/serialization/shared_ptr.hpp>
#include <boost/math/special_functions/nonfinite_num_facets.hpp>
#include <boost/iostreams/device/array.hpp>
#include <boost/iostreams/stream.hpp>
#include <boost/iostreams/stream_buffer.hpp>
#include <boost/blank.hpp>
#include <pinocchio/src/serialization/fwd.hxx>
#include <pinocchio/src/serialization/common.hxx>
#include <pinocchio/src/serialization/static-buffer.hxx>
#include <pinocchio/src/serialization/boost-blank.hxx>
#include <pinocchio/src/serialization/archive.hxx>
#include <pinocchio/src/serialization/serializable.hxx>
#include <pinocchio/src/serialization/vector.hxx>
#include <pinocchio/src/serialization/eigen.hxx>
#include <pinocchio/src/serialization/symmetric3.hxx>
#include <pinocchio/src/serialization/se3.hxx>
#include <pinocchio/src/serialization/motion.hxx>
#include <pinocchio/src/serialization/force.hxx>
#include <pinocchio/src/serialization/inertia.hxx>
#include <pinocchio/src/serialization/joints-motion-subspace.hxx>
#include <pinocchio/src/serialization/joints-motion.hxx>
#include <pinocchio/src/serialization/joints-transform.hxx>
#include <pinocchio/src/serialization/joints-model.hxx>
#include <pinocchio/src/serialization/frame.hxx>
#include <pinocchio/src/serialization/model.hxx>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace pin = pinocchio;
using Vec = Eigen::VectorXd;

struct State {
  Vec q, v, a, tau;
};

// The states file of rbd_timing --write: little-endian f64 n, nq, nv, then per state q, v, a, tau.
static std::vector<State> read_states(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  auto get = [&in]() {
    double x = 0;
    in.read(reinterpret_cast<char *>(&x), sizeof x);
    return x;
  };
  const int n = int(get()), nq = int(get()), nv = int(get());
  auto vec = [&](int k) {
    Vec x(k);
    for (int i = 0; i < k; ++i) x[i] = get();
    return x;
  };
  std::vector<State> out;
  for (int k = 0; k < n; ++k) {
    State s;
    s.q = vec(nq);
    s.v = vec(nv);
    s.a = vec(nv);
    s.tau = vec(nv);
    out.push_back(s);
  }
  if (!in) {
    std::fprintf(stderr, "truncated states file %s\n", path.c_str());
    std::exit(2);
  }
  return out;
}

using Algo = std::function<double(const State &)>;

// Median over `reps` batches of the mean time per call (µs) over all states.
static double time_us(const Algo &f, const std::vector<State> &st, int reps) {
  std::vector<double> batches;
  volatile double sink = 0;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (const auto &s : st) sink = sink + f(s);
    auto dt = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0);
    batches.push_back(dt.count() / double(st.size()));
  }
  std::sort(batches.begin(), batches.end());
  return batches[batches.size() / 2];
}

// The sum of M's upper triangle, column by column with Eigen's vectorised sum (one running sum
// over the 666 entries of a 36 x 36 triangle was a chain of dependent additions costing about
// 0.45 us of either side's CRBA time; rbd_timing sums the same way).
static double upper_sum(const Eigen::MatrixXd &m) {
  double s = 0;
  for (int j = 0; j < m.cols(); ++j) s += m.col(j).head(j + 1).sum();
  return s;
}

int main(int argc, char **argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: bench MODEL.bin STATES FRAME REPS\n");
    return 2;
  }
  pin::Model model;
  model.loadFromBinary(argv[1]);
  pin::Data data(model);
  const auto st = read_states(argv[2]);
  if (st.empty() || st[0].q.size() != model.nq || st[0].v.size() != model.nv) {
    std::fprintf(stderr, "states do not match the model (nq %d, nv %d)\n", model.nq, model.nv);
    return 2;
  }
  const auto frame = model.getFrameId(argv[3]);
  const int reps = std::atoi(argv[4]);
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, model.nv);
  const auto last = [&]() { return data.oMi.back().translation().sum(); };

  std::vector<std::pair<std::string, std::vector<Algo>>> algos = {
      {"forward_kinematics_q", {[&](const State &s) { pin::forwardKinematics(model, data, s.q); return last(); }}},
      {"forward_kinematics_qva",
       {[&](const State &s) { pin::forwardKinematics(model, data, s.q, s.v, s.a); return last(); }}},
      {"rnea", {[&](const State &s) { return pin::rnea(model, data, s.q, s.v, s.a).sum(); }}},
      {"crba",
       {[&](const State &s) { return upper_sum(pin::crba(model, data, s.q, pin::Convention::LOCAL)); },
        [&](const State &s) { return upper_sum(pin::crba(model, data, s.q, pin::Convention::WORLD)); }}},
      {"aba",
       {[&](const State &s) { return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::LOCAL).sum(); },
        [&](const State &s) { return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::WORLD).sum(); }}},
      {"nonlinear_effects", {[&](const State &s) { return pin::nonLinearEffects(model, data, s.q, s.v).sum(); }}},
      {"frame_jacobian",
       {[&](const State &s) {
         pin::computeJointJacobians(model, data, s.q);
         jac.setZero();
         pin::getFrameJacobian(model, data, frame, pin::LOCAL_WORLD_ALIGNED, jac);
         return jac.sum();
       }}},
      {"com_and_jacobian",
       {[&](const State &s) {
         pin::centerOfMass(model, data, s.q);
         return pin::jacobianCenterOfMass(model, data, s.q).sum();
       }}},
      {"centroidal_map", {[&](const State &s) { return pin::computeCentroidalMap(model, data, s.q).sum(); }}},
      {"crba_ltdl",
       {[&](const State &s) {
         pin::crba(model, data, s.q, pin::Convention::WORLD);
         pin::cholesky::decompose(model, data);
         return 0.0;
       }}},
  };

  std::string us, checks;
  for (const auto &[name, variants] : algos) {
    double best = 1e300;
    for (const auto &f : variants) best = std::min(best, time_us(f, st, reps));
    double c = 0;
    for (const auto &s : st) c += variants[0](s);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s\"%s\": %.4f", us.empty() ? "" : ", ", name.c_str(), best);
    us += buf;
    std::snprintf(buf, sizeof buf, "%s\"%s\": %.17e", checks.empty() ? "" : ", ", name.c_str(), c);
    checks += buf;
  }
  std::printf("{\"nv\": %d, \"us\": {%s}, \"checksum\": {%s}}\n", model.nv, us.c_str(), checks.c_str());
  return 0;
}
