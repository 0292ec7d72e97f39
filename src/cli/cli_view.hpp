// ccplan plan --out DIR: the interactive view.html beside the CSV files.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/checker.hpp"
#include "ccplan/scene.hpp"
#include "ccplan/trajectory.hpp"

namespace ccplan::cli {

/** \brief Writes outDir/view.html (ccplan::writeViewHtml) with plotly.js read from
 *  $CCPLAN_PLOTLY_JS or the path found when ccplan was configured. Returns true when written;
 *  otherwise prints one warning line on stderr saying why and how to fix it (the plan, the
 *  CSV files and the exit code stand: the view is for people, the CSVs for the robot). */
bool writePlanView(const std::string& outDir, const Scene& scene, const std::vector<Eigen::VectorXd>& path,
                   const std::optional<Trajectory>& trajectory, const Checker& checker, const std::string& subtitle);

}  // namespace ccplan::cli
