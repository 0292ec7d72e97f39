// trajectory.csv read back (the writer is Trajectory::toCsv) and the command checks.
#include "ccplan/trajectory/cable_commands.hpp"
#include "io/read_file.hpp"
#include "io/format.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace ccplan {

namespace {

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

CableCommands parseCableCommands(const std::string& text, const std::string& source, const Robot* robot) {
  std::istringstream in(text);
  std::string line;
  std::size_t lineNo = 0;
  auto fail = [&](const std::string& what) -> CableCommandsError {
    return CableCommandsError(source + ":" + std::to_string(lineNo) + ": " + what);
  };
  if (!std::getline(in, line)) {
    lineNo = 1;
    throw fail("empty file (expected a header t,...,dl1_1,...)");
  }
  lineNo = 1;
  const std::vector<std::string> header = splitCells(line);
  std::ptrdiff_t timeColumn = -1;
  std::vector<std::size_t> cableColumns;
  CableCommands c;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "t") timeColumn = static_cast<std::ptrdiff_t>(i);
    if (header[i].rfind("dl", 0) == 0) {
      cableColumns.push_back(i);
      c.cableNames.push_back(header[i]);
    }
  }
  if (timeColumn < 0) throw fail("no 't' column in the header");
  if (cableColumns.empty()) throw fail("no cable columns (dl1_1, ...) in the header");
  if (cableColumns.size() > 8) throw fail("more than 8 cable columns");
  if (robot) {
    std::vector<std::string> expected;
    for (std::size_t j = 0; j < robot->numSegments(); ++j)
      for (std::size_t k = 1; k <= robot->segment(j).holeAngles.size(); ++k)
        expected.push_back("dl" + std::to_string(j + 1) + "_" + std::to_string(k));
    if (expected != c.cableNames) {
      std::string e, g;
      for (const auto& s : expected) e += (e.empty() ? "" : ",") + s;
      for (const auto& s : c.cableNames) g += (g.empty() ? "" : ",") + s;
      throw fail("cable columns " + g + " do not match the robot's " + e);
    }
  }
  std::vector<double> times, values;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = splitCells(line);
    if (cells.size() != header.size())
      throw fail("expected " + std::to_string(header.size()) + " cells, got " + std::to_string(cells.size()));
    auto value = [&](std::size_t col) {
      const std::string& s = cells[col];
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size())
        throw fail("column " + header[col] + ": '" + s + "' is not a number");
      return v;
    };
    times.push_back(value(static_cast<std::size_t>(timeColumn)));
    for (std::size_t col : cableColumns) values.push_back(value(col));
  }
  if (times.empty()) throw fail("no data rows");
  const Eigen::Index rows = static_cast<Eigen::Index>(times.size()), cols = static_cast<Eigen::Index>(cableColumns.size());
  c.times = Eigen::Map<Eigen::VectorXd>(times.data(), rows);
  c.setpoints = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), rows, cols);
  return c;
}

CableCommands loadCableCommands(const std::string& path, const Robot* robot) {
  std::string text;
  try {
    // 1 GiB: the cap of the in-memory sample tables (trajectory/trajectory.hpp) the file was written from.
    text = detail::readRegularFile(path, std::size_t{1} << 30, "trajectory file");
  } catch (const std::runtime_error& e) {
    throw CableCommandsError(e.what());
  }
  return parseCableCommands(text, path, robot);
}

CableCommands cableCommands(const Trajectory& trajectory, double period) {
  const Eigen::MatrixXd table = trajectory.sample(period);
  CableCommands c;
  const std::vector<std::string> names = trajectory.columnNames();
  const Eigen::Index first = static_cast<Eigen::Index>(1 + trajectory.dof());
  c.cableNames.assign(names.begin() + first, names.end());
  c.times = table.col(0);
  c.setpoints = table.rightCols(table.cols() - first);
  return c;
}

Eigen::VectorXd cableRanges(const Robot& robot) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(robot.numCables()));
  Eigen::Index k = 0;
  double sum = 0.0;
  for (const Segment& s : robot.segments()) {
    sum += s.cableRadius * s.thetaMax;
    for (std::size_t h = 0; h < s.holeAngles.size(); ++h) r[k++] = sum;
  }
  return r;
}

std::optional<CommandIssue> validateCableCommands(const CableCommands& c, const Robot& robot,
                                                  const TrajectoryLimits& limits) {
  using Kind = CommandIssue::Kind;
  if (c.cables() != robot.numCables()) {
    CommandIssue i{Kind::BadTime, 0, 0, ""};
    i.message = "the trajectory has " + std::to_string(c.cables()) + " cables, the robot " +
                std::to_string(robot.numCables());
    return i;
  }
  const Eigen::VectorXd range = cableRanges(robot);
  auto name = [&](std::size_t k) { return k < c.cableNames.size() ? c.cableNames[k] : "cable " + std::to_string(k + 1); };
  for (std::size_t r = 0; r < c.rows(); ++r) {
    const Eigen::Index ri = static_cast<Eigen::Index>(r);
    const std::string row = "row " + std::to_string(r + 1);
    const double t = c.times[ri];
    if (!std::isfinite(t) || (r == 0 ? t < 0.0 : !(t > c.times[ri - 1])))
      return CommandIssue{Kind::BadTime, r + 1, 0,
                          row + ": time t = " + detail::formatNumber(t, 6) + " s is not finite or not after the previous row's"};
    for (std::size_t k = 0; k < c.cables(); ++k) {
      const Eigen::Index ki = static_cast<Eigen::Index>(k);
      const double v = c.setpoints(ri, ki);
      if (!std::isfinite(v)) return CommandIssue{Kind::NotFinite, r + 1, k, row + ", " + name(k) + ": setpoint is not finite"};
      if (std::abs(v) > range[ki] + kJumpToleranceMm)
        return CommandIssue{Kind::OutOfRange, r + 1, k,
                            row + ", " + name(k) + ": setpoint " + detail::formatNumber(v, 6) + " mm is outside the cable's range +-" +
                                detail::formatNumber(range[ki], 6) + " mm (theta limits)"};
      if (r > 0) {
        const double step = std::abs(v - c.setpoints(ri - 1, ki)), dt = t - c.times[ri - 1];
        const double allowed = limits.cableVelocity * dt + kJumpToleranceMm;
        if (step > allowed)
          return CommandIssue{Kind::Jump, r + 1, k,
                              row + ", " + name(k) + ": jump of " + detail::formatNumber(step, 6) + " mm in " + detail::formatNumber(dt, 6) +
                                  " s exceeds the " + detail::formatNumber(allowed, 6) + " mm the cable velocity limit " +
                                  detail::formatNumber(limits.cableVelocity, 6) + " mm/s allows"};
      }
    }
  }
  return std::nullopt;
}

}  // namespace ccplan
