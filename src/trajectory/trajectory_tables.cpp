// The sampled tables of a Trajectory: sample(), CSV (in memory or streamed to a file) and
// JSON. Timing, blending and certification are trajectory.cpp's.
#include "ccplan/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "io/format.hpp"

namespace ccplan {

namespace {
/** The most rows sample(), toCsv() and toJson() build in memory may need, bytes. writeCsv
 *  streams its rows instead and is bounded by the 1e8-sample cap alone. */
constexpr double kMaxTableBytes = 1024.0 * 1024.0 * 1024.0;
constexpr double kMaxSamples = 1e8;

/** The sample times k * period (k = 0..steps) and, when the last falls short, the duration. */
struct SampleGrid {
  std::size_t steps = 0;
  bool extraEnd = false;
  std::size_t count() const { return steps + 1 + (extraEnd ? 1 : 0); }
  double time(std::size_t k, double period, double duration) const {
    return k > steps ? duration : std::min(static_cast<double>(k) * period, duration);
  }
};

SampleGrid sampleGrid(double duration, double period) {
  detail::requirePositive(period, "period");
  const double count = std::floor(duration / period * (1.0 + 1e-12));
  if (!(count <= kMaxSamples))
    throw std::invalid_argument("period " + detail::formatNumber(period, 9) + " s gives more than 1e8 samples for " + detail::formatNumber(duration, 9) +
                                " s");
  SampleGrid g;
  g.steps = static_cast<std::size_t>(count);
  g.extraEnd = duration - std::min(static_cast<double>(g.steps) * period, duration) > 1e-9 * period;
  return g;
}

/** Refuses a table whose rows would take more than kMaxTableBytes in memory. */
void requireTableFits(const SampleGrid& g, double bytesPerRow, double period, const char* what) {
  if (static_cast<double>(g.count()) * bytesPerRow > kMaxTableBytes)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(g.count()) + " samples at period " +
                                detail::formatNumber(period, 9) + " s need more than 1 GiB in memory (writeCsv streams them to a file)");
}
}  // namespace

std::vector<double> Trajectory::sampleTimes(double period) const {
  const SampleGrid g = sampleGrid(duration_, period);
  requireTableFits(g, 8.0, period, "sampleTimes");
  std::vector<double> times;
  times.reserve(g.count());
  for (std::size_t k = 0; k < g.count(); ++k) times.push_back(g.time(k, period, duration_));
  return times;
}

Eigen::MatrixXd Trajectory::sample(double period) const {
  requireTableFits(sampleGrid(duration_, period), 8.0 * static_cast<double>(2 + dof() + numCables()), period,
                   "sample");
  const std::vector<double> times = sampleTimes(period);
  const auto n = static_cast<Eigen::Index>(dof()), m = static_cast<Eigen::Index>(numCables());
  Eigen::MatrixXd table(static_cast<Eigen::Index>(times.size()), 1 + n + m);
  Eigen::VectorXd q(n), qd(n), qdd(n), dl(m), dld(m);
  for (std::size_t r = 0; r < times.size(); ++r) {
    evaluate(times[r], q, qd, qdd, dl, dld);
    const auto row = static_cast<Eigen::Index>(r);
    table(row, 0) = times[r];
    table.row(row).segment(1, n) = q.transpose();
    table.row(row).segment(1 + n, m) = dl.transpose();
  }
  return table;
}

std::vector<std::string> Trajectory::columnNames() const {
  std::vector<std::string> names{"t"};
  for (std::size_t i = 1; i <= robot_.numSegments(); ++i) {
    names.push_back("theta" + std::to_string(i));
    names.push_back("phi" + std::to_string(i));
  }
  for (std::size_t j = 0; j < robot_.numSegments(); ++j)
    for (std::size_t k = 1; k <= robot_.segment(j).holeAngles.size(); ++k)
      names.push_back("dl" + std::to_string(j + 1) + "_" + std::to_string(k));
  return names;
}

std::string Trajectory::csvHeader() const {
  std::string h;
  for (const std::string& c : columnNames()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string Trajectory::toCsv(double period) const {
  requireTableFits(sampleGrid(duration_, period), 24.0 * static_cast<double>(2 + dof() + numCables()), period,
                   "toCsv");
  const Eigen::MatrixXd table = sample(period);
  std::string out = csvHeader() + "\n";
  char buf[40];
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    for (Eigen::Index c = 0; c < table.cols(); ++c) {
      std::snprintf(buf, sizeof buf, c == 0 ? "%.10g" : ",%.10g", table(r, c));
      out += buf;
    }
    out += '\n';
  }
  return out;
}

void Trajectory::writeCsv(const std::string& path, double period) const {
  // Row by row into the file (the same text as toCsv), so the size is bounded by the disk,
  // not by memory; every write, the flush and the close are checked.
  const SampleGrid g = sampleGrid(duration_, period);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot open " + path + " for writing");
  bool ok = std::fputs((csvHeader() + "\n").c_str(), f) >= 0;
  const auto n = static_cast<Eigen::Index>(dof()), m = static_cast<Eigen::Index>(numCables());
  Eigen::VectorXd q(n), qd(n), qdd(n), dl(m), dld(m);
  for (std::size_t k = 0; ok && k < g.count(); ++k) {
    const double t = g.time(k, period, duration_);
    evaluate(t, q, qd, qdd, dl, dld);
    ok = std::fprintf(f, "%.10g", t) > 0;
    for (Eigen::Index c = 0; ok && c < n; ++c) ok = std::fprintf(f, ",%.10g", q[c]) > 0;
    for (Eigen::Index c = 0; ok && c < m; ++c) ok = std::fprintf(f, ",%.10g", dl[c]) > 0;
    ok = ok && std::fputc('\n', f) != EOF;
  }
  ok = ok && std::fflush(f) == 0 && !std::ferror(f);
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) throw std::runtime_error("cannot write " + path + " (disk full or file too large?)");
}

std::string Trajectory::toJson(double period) const {
  using Json = nlohmann::ordered_json;
  requireTableFits(sampleGrid(duration_, period), 96.0 * static_cast<double>(2 + dof() + numCables()), period,
                   "toJson");
  const Eigen::MatrixXd table = sample(period);
  Json j;
  j["format"] = "ccplan.trajectory";
  j["version"] = 1;
  j["duration_s"] = duration_;
  j["minimum_duration_s"] = minimumDuration_;
  j["period_s"] = period;
  j["blend"] = options_.blend;
  j["blend_fallbacks"] = blendFallbacks_;
  const Eigen::VectorXd v = limits_.jointVelocityLimits(dof()), a = limits_.jointAccelerationLimits(dof());
  j["limits"] = {{"joint_velocity_rad_s", std::vector<double>(v.data(), v.data() + v.size())},
                 {"joint_acceleration_rad_s2", std::vector<double>(a.data(), a.data() + a.size())},
                 {"cable_velocity_mm_s", limits_.cableVelocity},
                 {"cable_acceleration_mm_s2", limits_.cableAcceleration}};
  Json segs = Json::array();
  for (const TrajectoryPiece& s : pieces_)
    segs.push_back({{"from_waypoint", s.fromWaypoint}, {"to_waypoint", s.toWaypoint},
                    {"start_s", s.startTime}, {"duration_s", s.duration}, {"blended", s.blended}});
  j["pieces"] = segs;
  Json wps = Json::array();
  for (const Eigen::VectorXd& w : waypoints_) wps.push_back(std::vector<double>(w.data(), w.data() + w.size()));
  j["waypoints"] = wps;
  j["columns"] = columnNames();
  j["units"] = "t: s; theta, phi: rad (phi wrapped to [0, 2 pi)); dl: mm";
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < table.cols(); ++c) row.push_back(table(r, c));
    rows.push_back(std::move(row));
  }
  j["samples"] = std::move(rows);
  return j.dump(2);
}

}  // namespace ccplan
