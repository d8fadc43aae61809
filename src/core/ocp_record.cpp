#include "iwander_cbmpc/core/ocp_record.h"

#include <cmath>
#include <iomanip>
#include <istream>
#include <ostream>
#include <sstream>

namespace iwander_cbmpc {

namespace {

constexpr const char* kMagic = "cbmpc-ocp-record";
// Version 2 adds each obstacle's too-close flag, version 3 widens it to the point kind (side
// surface); versions 1 and 2 still read.
constexpr int kVersion = 3;

void writeTriple(std::ostream& out, const Eigen::Vector3d& v) {
  out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
}

class Reader {
 public:
  Reader(std::istream& in, std::string& error) : in_(in), error_(error) {}

  bool key(const char* expected) {
    std::string word;
    if (!(in_ >> word) || word != expected) {
      return fail(std::string("expected '") + expected + "', got '" + word + "'");
    }
    return true;
  }
  bool number(double& value) {
    std::string word;
    if (!(in_ >> word)) return fail("truncated record");
    std::istringstream parse(word);
    if (!(parse >> value) || !parse.eof() || !std::isfinite(value)) {
      return fail("'" + word + "' is not a finite number");
    }
    return true;
  }
  bool count(int& value, int max) {
    double v = 0.0;
    if (!number(v)) return false;
    if (v < 0.0 || v > max || v != std::floor(v)) return fail("count out of range");
    value = static_cast<int>(v);
    return true;
  }
  bool triple(Eigen::Vector3d& v) { return number(v.x()) && number(v.y()) && number(v.z()); }
  bool word(std::string& w) {
    if (!(in_ >> w)) return fail("truncated record");
    return true;
  }
  bool fail(const std::string& why) {
    error_ = why;
    return false;
  }

 private:
  std::istream& in_;
  std::string& error_;
};

}  // namespace

void writeOcpRecord(std::ostream& out, const OcpData& data, const InputSequence& warm) {
  const std::streamsize precision = out.precision();
  out << std::setprecision(17);
  const std::size_t n = warm.size();
  out << kMagic << ' ' << kVersion << '\n' << "horizon " << n << '\n' << "reference\n";
  for (const State& x : data.reference) writeTriple(out, x);
  out << "previous_input ";
  writeTriple(out, data.previous_input);
  out << "previous_input2 ";
  writeTriple(out, data.previous_input2);
  out << "row_face " << toString(data.row_face) << '\n';
  out << "effort_term " << toString(data.effort_term) << '\n';
  out << "jerk_term " << toString(data.jerk_term) << '\n';
  out << "yaw_band " << data.yaw_band << '\n' << "yaw_rate_reference";
  for (std::size_t k = 0; k < n; ++k) {
    out << ' ' << (k < data.yaw_rate_reference.size() ? data.yaw_rate_reference[k] : 0.0);
  }
  out << '\n' << "reference_inputs " << data.reference_inputs.size() << '\n';
  for (const Input& u : data.reference_inputs) writeTriple(out, u);
  out << "obstacles " << data.obstacles.size() << '\n';
  for (std::size_t i = 0; i < data.obstacles.size(); ++i) {
    out << data.obstacles[i].x() << ' ' << data.obstacles[i].y() << ' ' << data.floorOf(i) << ' '
        << static_cast<int>(data.kindOf(i)) << '\n';
  }
  out << "warm\n";
  for (const Input& u : warm) writeTriple(out, u);
  out << "end\n";
  out.precision(precision);
}

bool readOcpRecord(std::istream& in, OcpRecord& record, std::string& error) {
  Reader r(in, error);
  constexpr int kMaxCount = 100000;
  double version = 0.0;
  if (!r.key(kMagic) || !r.number(version)) return false;
  if (!(version == 1 || version == 2 || version == kVersion)) {
    return r.fail("unsupported record version");
  }
  int n = 0;
  if (!r.key("horizon") || !r.count(n, kMaxCount)) return false;
  if (n < 1) return r.fail("horizon must be at least 1");
  OcpData& d = record.data;
  d = OcpData();
  if (!r.key("reference")) return false;
  d.reference.assign(static_cast<std::size_t>(n) + 1, State::Zero());
  for (State& x : d.reference) {
    if (!r.triple(x)) return false;
  }
  if (!r.key("previous_input") || !r.triple(d.previous_input)) return false;
  if (!r.key("previous_input2") || !r.triple(d.previous_input2)) return false;
  std::string word;
  if (!r.key("row_face") || !r.word(word)) return false;
  if (!parseRowFace(word, d.row_face)) return r.fail("unknown row_face '" + word + "'");
  if (!r.key("effort_term") || !r.word(word)) return false;
  if (!parseInputPenalty(word, d.effort_term)) return r.fail("unknown effort_term '" + word + "'");
  if (!r.key("jerk_term") || !r.word(word)) return false;
  if (!parseInputPenalty(word, d.jerk_term)) return r.fail("unknown jerk_term '" + word + "'");
  if (!r.key("yaw_band") || !r.number(d.yaw_band)) return false;
  if (!r.key("yaw_rate_reference")) return false;
  d.yaw_rate_reference.assign(static_cast<std::size_t>(n), 0.0);
  for (double& w : d.yaw_rate_reference) {
    if (!r.number(w)) return false;
  }
  int m = 0;
  if (!r.key("reference_inputs") || !r.count(m, kMaxCount)) return false;
  if (m != 0 && m != n) return r.fail("reference_inputs must hold 0 or N inputs");
  d.reference_inputs.assign(static_cast<std::size_t>(m), Input::Zero());
  for (Input& u : d.reference_inputs) {
    if (!r.triple(u)) return false;
  }
  int points = 0;
  if (!r.key("obstacles") || !r.count(points, kMaxCount)) return false;
  d.obstacles.assign(static_cast<std::size_t>(points), Point2::Zero());
  d.barrier_floor.assign(static_cast<std::size_t>(points), 0.0);
  if (version >= 2) d.point_kinds.assign(static_cast<std::size_t>(points), PointKind::kSample);
  // Version 2 has 0 (sample) and 1 (near end); version 3 also 2 (side surface).
  const double largest_kind = version >= 3 ? 2.0 : 1.0;
  for (int i = 0; i < points; ++i) {
    if (!r.number(d.obstacles[i].x()) || !r.number(d.obstacles[i].y()) ||
        !r.number(d.barrier_floor[i])) {
      return false;
    }
    if (version >= 2) {
      double kind = 0.0;
      if (!r.number(kind)) return false;
      if (!(kind >= 0.0 && kind <= largest_kind && kind == std::floor(kind))) {
        return r.fail(version >= 3 ? "point kind must be 0, 1 or 2" : "too_close flag must be 0 or 1");
      }
      d.point_kinds[static_cast<std::size_t>(i)] = static_cast<PointKind>(static_cast<int>(kind));
    }
  }
  if (!r.key("warm")) return false;
  record.warm.assign(static_cast<std::size_t>(n), Input::Zero());
  for (Input& u : record.warm) {
    if (!r.triple(u)) return false;
  }
  return r.key("end");
}

}  // namespace iwander_cbmpc
