// ccplan plan --out DIR: view.html (see cli_view.hpp).
#include "cli_view.hpp"

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "ccplan/viz/view.hpp"

#ifndef CCPLAN_PLOTLY_JS_DEFAULT
#define CCPLAN_PLOTLY_JS_DEFAULT ""
#endif

namespace ccplan::cli {

bool writePlanView(const std::string& file, const std::string& shown, const Scene& scene, const PlanResult& result,
                   const std::optional<Trajectory>& trajectory) {
  auto warn = [&](const std::string& why) {
    std::cerr << "ccplan plan: warning: " << shown << " not written: " << why << "\n";
    return false;
  };
  if (!trajectory) return warn("there is no path to show (the plan was not solved)");
  const char* env = std::getenv("CCPLAN_PLOTLY_JS");
  const std::string js = env && *env ? env : CCPLAN_PLOTLY_JS_DEFAULT;
  const std::string fix = " (install the plotly Python package, `pip install plotly`, and set CCPLAN_PLOTLY_JS to "
                          "its plotly/package_data/plotly.min.js; or pass --no-view)";
  if (js.empty()) return warn("plotly.min.js was not found when ccplan was built" + fix);
  std::ifstream in(js, std::ios::binary);
  std::ostringstream text;
  if (in.is_open()) text << in.rdbuf();
  if (!in.is_open() || text.str().empty()) return warn("cannot read plotly.js from '" + js + "'" + fix);
  try {
    ViewOptions o;
    o.subtitle = result.planner + ", " + result.checker + " checker";
    writeViewHtml(file, scene, result.path, *trajectory, text.str(), result.collisionChecker.get(), o);
  } catch (const std::exception& e) {
    return warn(e.what());
  }
  return true;
}

}  // namespace ccplan::cli
