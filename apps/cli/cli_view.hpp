// ccplan plan --out DIR: the interactive view.html beside the CSV files.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/planning/plan.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace ccplan::cli {

/** \brief Writes the interactive view of a plan result to file (ccplan::writeViewHtml), with
 *  plotly.js read from $CCPLAN_PLOTLY_JS or the path found when ccplan was configured; shown is
 *  the name it will have for the user (the --out file after the commit). Returns true when
 *  written; otherwise prints one warning line on stderr saying why and how to fix it (the plan,
 *  the CSV files and the exit code stand: the view is for people, the CSVs for the robot). */
bool writePlanView(const std::string& file, const std::string& shown, const Scene& scene, const PlanResult& result,
                   const std::optional<Trajectory>& trajectory);

}  // namespace ccplan::cli
