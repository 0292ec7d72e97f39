// Robot description files (schema at parseRobot in kinematics/robot_file.hpp).
#include "ccplan/kinematics/robot_file.hpp"
#include "io/read_file.hpp"
#include "io/format.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include <nlohmann/json.hpp>

namespace ccplan {

namespace {

using nlohmann::json;

constexpr double kDeg = kPi / 180.0;

std::string child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string element(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

/** \brief Reads one parsed document against the schema; every failure names the JSON path. */
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw RobotFileError(source_ + ": " + (path.empty() ? "(top level)" : path) + ": " + what);
  }

  RobotDescription read(const json& j) const {
    object(j, "");
    allowKeys(j, "", {"name", "body_radius", "cables_per_segment", "segments", "limits"});
    RobotDescription d;
    if (j.contains("name")) {
      if (!j.at("name").is_string()) fail("name", "must be a string (got " + std::string(j.at("name").type_name()) + ")");
      d.name = j.at("name").get<std::string>();
    }
    const double bodyRadius = j.contains("body_radius") ? positive(j.at("body_radius"), "body_radius") : 10.0;
    std::size_t perSegment = 3;
    if (j.contains("cables_per_segment")) {
      const json& c = j.at("cables_per_segment");
      if (!c.is_number_integer() || (c.get<long long>() != 3 && c.get<long long>() != 4))
        fail("cables_per_segment", "must be 3 or 4 (got " + c.dump() + ")");
      perSegment = static_cast<std::size_t>(c.get<long long>());
    }
    if (!j.contains("segments")) fail("segments", "missing");
    const json& a = j.at("segments");
    if (!a.is_array() || a.empty())
      fail("segments", "must be a non-empty array (got " + (a.is_array() ? std::string("an empty array") : std::string(a.type_name())) + ")");
    std::vector<Segment> segments;
    for (std::size_t i = 0; i < a.size(); ++i) segments.push_back(segment(a[i], i, a.size(), perSegment));
    try {
      d.robot = Robot(segments, bodyRadius);
    } catch (const std::invalid_argument& e) {
      fail("segments", e.what());
    }
    if (j.contains("limits")) d.limits = limits(j.at("limits"), d.robot.dof());
    return d;
  }

 private:
  void object(const json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, "must be an object (got " + std::string(j.type_name()) + ")");
  }
  void allowKeys(const json& j, const std::string& path, std::initializer_list<const char*> keys) const {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) != keys.end())
        continue;
      std::string allowed;
      for (const char* k : keys) allowed += (allowed.empty() ? "" : ", ") + std::string(k);
      fail(child(path, it.key()), "unknown key (allowed: " + allowed + ")");
    }
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "must be a number (got " + std::string(j.type_name()) + ")");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be finite (got " + detail::formatNumber(v) + ")");
    return v;
  }
  double positive(const json& j, const std::string& path) const {
    const double v = number(j, path);
    if (!(v > 0.0)) fail(path, "must be > 0 (got " + detail::formatNumber(v) + ")");
    return v;
  }
  double nonNegative(const json& j, const std::string& path) const {
    const double v = number(j, path);
    if (v < 0.0) fail(path, "must be >= 0 (got " + detail::formatNumber(v) + ")");
    return v;
  }

  Segment segment(const json& j, std::size_t i, std::size_t count, std::size_t perSegment) const {
    const std::string path = element("segments", i);
    object(j, path);
    allowKeys(j, path, {"bending_length", "rigid_length", "cable_radius", "hole_angles_deg", "theta_min_deg", "theta_max_deg"});
    Segment s;
    if (!j.contains("bending_length")) fail(child(path, "bending_length"), "missing");
    s.bendingLength = positive(j.at("bending_length"), child(path, "bending_length"));
    if (j.contains("rigid_length")) s.rigidLength = nonNegative(j.at("rigid_length"), child(path, "rigid_length"));
    if (j.contains("cable_radius")) s.cableRadius = positive(j.at("cable_radius"), child(path, "cable_radius"));
    if (j.contains("hole_angles_deg")) {
      const std::string hp = child(path, "hole_angles_deg");
      const json& h = j.at("hole_angles_deg");
      if (!h.is_array() || (h.size() != 3 && h.size() != 4))
        fail(hp, "must be an array of 3 or 4 angles (got " +
                     (h.is_array() ? "an array of " + std::to_string(h.size()) : std::string(h.type_name())) + ")");
      for (std::size_t k = 0; k < h.size(); ++k) s.holeAngles.push_back(number(h[k], element(hp, k)) * kDeg);
    } else {
      // Evenly interleaved: the n N holes at 360 / (n N) intervals, segment i taking every N-th.
      const double step = kTwoPi / static_cast<double>(perSegment * count);
      for (std::size_t k = 0; k < perSegment; ++k) s.holeAngles.push_back(static_cast<double>(i + k * count) * step);
    }
    if (j.contains("theta_min_deg")) s.thetaMin = nonNegative(j.at("theta_min_deg"), child(path, "theta_min_deg")) * kDeg;
    if (j.contains("theta_max_deg")) s.thetaMax = positive(j.at("theta_max_deg"), child(path, "theta_max_deg")) * kDeg;
    if (s.thetaMax > kPi + 1e-12) fail(child(path, "theta_max_deg"), "must be <= 180 (got " + detail::formatNumber(s.thetaMax / kDeg) + ")");
    if (s.thetaMin > s.thetaMax) fail(child(path, "theta_min_deg"), "must be <= theta_max_deg");
    return s;
  }

  TrajectoryLimits limits(const json& j, std::size_t dof) const {
    const std::string path = "limits";
    object(j, path);
    allowKeys(j, path, {"theta_velocity", "theta_acceleration", "phi_velocity", "phi_acceleration", "cable_velocity",
                        "cable_acceleration", "joint_velocity", "joint_acceleration"});
    TrajectoryLimits l;
    auto field = [&](const char* key, double& out) {
      if (j.contains(key)) out = positive(j.at(key), child(path, key));
    };
    field("theta_velocity", l.thetaVelocity);
    field("theta_acceleration", l.thetaAcceleration);
    field("phi_velocity", l.phiVelocity);
    field("phi_acceleration", l.phiAcceleration);
    field("cable_velocity", l.cableVelocity);
    field("cable_acceleration", l.cableAcceleration);
    auto perJoint = [&](const char* key, Eigen::VectorXd& out) {
      if (!j.contains(key)) return;
      const std::string p = child(path, key);
      const json& a = j.at(key);
      if (!a.is_array() || a.size() != dof)
        fail(p, "must be an array of " + std::to_string(dof) + " numbers, one per joint (got " +
                    (a.is_array() ? "an array of " + std::to_string(a.size()) : std::string(a.type_name())) + ")");
      out.resize(static_cast<Eigen::Index>(dof));
      for (std::size_t k = 0; k < dof; ++k) out[static_cast<Eigen::Index>(k)] = positive(a[k], element(p, k));
    };
    perJoint("joint_velocity", l.jointVelocity);
    perJoint("joint_acceleration", l.jointAcceleration);
    return l;
  }

  std::string source_;
};

}  // namespace

RobotDescription parseRobot(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw RobotFileError(source + ": not valid JSON: " + e.what());
  } catch (const json::exception& e) {
    throw RobotFileError(source + ": " + e.what());
  }
  return Reader(source).read(j);
}

RobotDescription loadRobot(const std::string& path) {
  std::string text;
  try {
    text = detail::readRegularFile(path, std::size_t{1} << 20, "robot file");  // a robot file is a few hundred bytes
  } catch (const std::runtime_error& e) {
    throw RobotFileError(e.what());
  }
  return parseRobot(text, path);
}

std::string robotToJson(const RobotDescription& d) {
  json j = json::object();
  if (!d.name.empty()) j["name"] = d.name;
  j["body_radius"] = d.robot.bodyRadius();
  json segs = json::array();
  for (const Segment& s : d.robot.segments()) {
    json h = json::array();
    for (double a : s.holeAngles) h.push_back(a / kDeg);
    segs.push_back({{"bending_length", s.bendingLength},
                    {"rigid_length", s.rigidLength},
                    {"cable_radius", s.cableRadius},
                    {"hole_angles_deg", h},
                    {"theta_min_deg", s.thetaMin / kDeg},
                    {"theta_max_deg", s.thetaMax / kDeg}});
  }
  j["segments"] = segs;
  const TrajectoryLimits& l = d.limits;
  json lj{{"theta_velocity", l.thetaVelocity}, {"theta_acceleration", l.thetaAcceleration},
          {"phi_velocity", l.phiVelocity},     {"phi_acceleration", l.phiAcceleration},
          {"cable_velocity", l.cableVelocity}, {"cable_acceleration", l.cableAcceleration}};
  auto vec = [](const Eigen::VectorXd& v) {
    json a = json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
    return a;
  };
  if (l.jointVelocity.size() > 0) lj["joint_velocity"] = vec(l.jointVelocity);
  if (l.jointAcceleration.size() > 0) lj["joint_acceleration"] = vec(l.jointAcceleration);
  j["limits"] = lj;
  return j.dump(2) + "\n";
}

}  // namespace ccplan
