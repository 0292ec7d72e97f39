#include "ccplan/planning/ompl/setup.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/stride/STRIDE.h>

#include "ccplan/planning/ompl/irrt_connect.hpp"
#include "planning/ompl/problem.hpp"
#include "planning/plan_steps.hpp"
#include "io/format.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ccplan::ompl_setup {

namespace {

/** An OMPL planner whose own random generator (a protected member) is seeded too: OMPL seeds
 *  every generator from one process-wide sequence, so without this the path depends on how
 *  many generators the process made before. */
template <class P>
class Seeded : public P, public PlannerHooks {
 public:
  template <class... Args>
  Seeded(std::uint32_t seed, bool reusable, Args&&... args) : P(std::forward<Args>(args)...), reusable_(reusable) {
    reseed(seed);
  }
  void reseed(std::uint32_t seed) override {
    if constexpr (kDrawsFromRng) this->rng_.setLocalSeed(seed);
  }
  bool reusable() const override { return reusable_; }
  bool countTrees(std::uint64_t&, std::uint64_t&) const override { return false; }

 private:
  // IRRT-Connect draws every random number from its state sampler (its solve replaces
  // RRTConnect's), so seeding its generator would be work without effect.
  static constexpr bool kDrawsFromRng = !std::is_base_of_v<IRRTConnect, P>;
  bool reusable_;
};

/** A planner of the RRT-Connect family (its two trees and connection point are RRTConnect's
 *  protected members) that counts its graph itself: the vertices of both trees, and those of
 *  degree <= 1 counting the parent edges and the edge joining the trees, which is the graph
 *  RRTConnect::getPlannerData builds (without building it: no allocation once the scratch
 *  vectors have grown). */
template <class P>
class TreeCounted : public Seeded<P> {
 public:
  using Seeded<P>::Seeded;

  bool countTrees(std::uint64_t& nodes, std::uint64_t& leaves) const override {
    all_.clear();
    for (const auto* tree : {&this->tStart_, &this->tGoal_}) {
      if (!*tree) continue;
      (*tree)->list(part_);
      all_.insert(all_.end(), part_.begin(), part_.end());
    }
    std::sort(all_.begin(), all_.end());
    degree_.assign(all_.size(), 0);
    auto index = [&](const Motion* m) {
      return static_cast<std::size_t>(std::lower_bound(all_.begin(), all_.end(), m) - all_.begin());
    };
    for (const Motion* m : all_)
      if (m->parent) {
        ++degree_[index(m)];
        ++degree_[index(m->parent)];
      }
    const auto& link = this->connectionPoint_;
    if (link.first && link.second)
      for (std::size_t i = 0; i < all_.size(); ++i)
        if (all_[i]->state == link.first || all_[i]->state == link.second) ++degree_[i];
    nodes = all_.size();
    leaves = static_cast<std::uint64_t>(std::count_if(degree_.begin(), degree_.end(), [](unsigned d) { return d <= 1; }));
    return true;
  }

 private:
  using Motion = typename og::RRTConnect::Motion;
  mutable std::vector<Motion*> all_, part_;
  mutable std::vector<unsigned> degree_;
};

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&, std::uint32_t)>;

/** A seeded planner; reusable: clear() returns it to the state of a new one (checked for
 *  each such planner by comparing a reused planner's paths with new ones'). */
template <class P>
PlannerFactory seeded(bool reusable) {
  return [reusable](const ob::SpaceInformationPtr& si, std::uint32_t seed) -> ob::PlannerPtr {
    return std::make_shared<Seeded<P>>(seed, reusable, si);
  };
}
/** An OMPL planner ccplan cannot seed (threads, or generators OMPL gives no access to). */
template <class P>
PlannerFactory unseeded() {
  return [](const ob::SpaceInformationPtr& si, std::uint32_t) -> ob::PlannerPtr { return std::make_shared<P>(si); };
}

/** OMPL geometric planners by name (OMPL itself has no such registry outside OMPL.app), and
 *  ccplan's stock RRT-Connect, "rrtconnect". IRRT-Connect ("irrt") needs the options and is
 *  made in makePlanner. */
const std::map<std::string, PlannerFactory>& plannerRegistry() {
  static const std::map<std::string, PlannerFactory> r = {
      {"rrtconnect",
       [](const ob::SpaceInformationPtr& si, std::uint32_t seed) -> ob::PlannerPtr {
         return std::make_shared<TreeCounted<og::RRTConnect>>(seed, true, si, false);
       }},
      {"RRT", seeded<og::RRT>(true)},
      {"RRTstar", seeded<og::RRTstar>(false)},
      {"BiTRRT", unseeded<og::BiTRRT>()},
      {"TRRT", seeded<og::TRRT>(true)},
      {"LazyRRT", seeded<og::LazyRRT>(true)},
      {"PRM", unseeded<og::PRM>()},
      {"PRMstar", unseeded<og::PRMstar>()},
      {"LazyPRM", unseeded<og::LazyPRM>()},
      {"EST", seeded<og::EST>(true)},
      {"BiEST", seeded<og::BiEST>(true)},
      {"SBL", seeded<og::SBL>(true)},
      {"KPIECE1", unseeded<og::KPIECE1>()},
      {"BKPIECE1", unseeded<og::BKPIECE1>()},
      {"LBKPIECE1", unseeded<og::LBKPIECE1>()},
      {"STRIDE", unseeded<og::STRIDE>()},
      {"FMT", unseeded<og::FMT>()},
      {"BFMT", unseeded<og::BFMT>()},
      {"BITstar", unseeded<og::BITstar>()},
  };
  return r;
}

/** OMPL's names of the two planners ccplan names itself. */
const std::map<std::string, std::string>& plannerAliases() {
  static const std::map<std::string, std::string> a = {{"IRRTConnect", "irrt"}, {"RRTConnect", "rrtconnect"}};
  return a;
}


/** The space's samplers. One a planner lets go of (clear() frees it) comes back here and is
 *  handed out again re-seeded, which gives it the state of a new one: a reused planner's solve
 *  then seeds one generator instead of making one (OMPL seeds each new generator from its
 *  process-wide sequence) and seeding it again, and allocates no sampler. All samplers of a
 *  pool are of its one space. */
class SamplerPool : public std::enable_shared_from_this<SamplerPool> {
 public:
  SamplerPool(std::shared_ptr<RunCounters> counters, std::shared_ptr<const std::uint32_t> seed)
      : counters_(std::move(counters)), seed_(std::move(seed)) {}

  ob::StateSamplerPtr get(const ob::StateSpace* space) {
    std::unique_ptr<CountingSampler> sampler;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        sampler = std::move(free_.back());
        free_.pop_back();
      }
    }
    if (sampler)
      sampler->reseed(*seed_);
    else
      sampler = std::make_unique<CountingSampler>(space, counters_, *seed_);
    // The deleter holds the pool: a sampler may outlive the space's allocator.
    return {sampler.release(), [pool = shared_from_this()](ob::StateSampler* s) {
              pool->giveBack(std::unique_ptr<CountingSampler>(static_cast<CountingSampler*>(s)));
            }};
  }

 private:
  void giveBack(std::unique_ptr<CountingSampler> sampler) {
    const std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(sampler));
  }

  std::shared_ptr<RunCounters> counters_;
  std::shared_ptr<const std::uint32_t> seed_;  ///< the seed of the run, set by the planner before each solve
  std::mutex mutex_;  ///< planners may allocate and free samplers in their threads
  std::vector<std::unique_ptr<CountingSampler>> free_;
};

}  // namespace

std::string canonicalPlannerName(const std::string& name) {
  if (name == "irrt" || plannerRegistry().count(name)) return name;
  const auto alias = plannerAliases().find(name);
  return alias == plannerAliases().end() ? std::string() : alias->second;
}

std::string checkedPlannerName(const PlanOptions& options) {
  const std::string name = canonicalPlannerName(options.planner);
  if (name.empty())
    throw std::invalid_argument("unknown planner '" + options.planner + "' (known: " + plannerNames() + ")");
  const std::string error = detail::optionsError(options, name);
  if (!error.empty()) throw std::invalid_argument(error);
  return name;
}

std::string plannerNames() {
  std::string s = "irrt, rrtconnect";
  for (const auto& kv : plannerRegistry())
    if (kv.first != "rrtconnect") s += ", " + kv.first;
  return s;
}

SpaceParts makeSpaceInformation(const CheckerPtr& checker, double clearanceFloor, std::uint32_t seed) {
  SpaceParts p;
  p.counters = std::make_shared<RunCounters>();
  p.seed = std::make_shared<std::uint32_t>(seed);
  p.space = std::make_shared<ConfigSpace>(checker->robot());
  auto pool = std::make_shared<SamplerPool>(p.counters, p.seed);
  p.space->setStateSamplerAllocator([pool](const ob::StateSpace* s) { return pool->get(s); });
  p.si = std::make_shared<ob::SpaceInformation>(p.space);
  p.validity = std::make_shared<CheckerValidity>(p.si, checker, p.counters);
  p.motionValidator = std::make_shared<CertifiedMotionValidator>(p.si, checker, clearanceFloor, p.counters);
  p.si->setStateValidityChecker(p.validity);
  p.si->setMotionValidator(p.motionValidator);
  p.si->setup();
  return p;
}

void SpaceParts::useClearanceCache() {
  if (cache) return;
  cache = std::make_shared<ClearanceCache>(space->robot().dof());
  validity->setCache(cache);
  motionValidator->setCache(cache);
}

namespace {

/** PlanOptions::plannerParams into the planner's OMPL ParamSet, refusing what has a field of its
 *  own (one place per setting) and what the planner does not take. */
void setPlannerParams(const std::string& name, ob::Planner& planner, const std::map<std::string, std::string>& params) {
  for (const auto& [key, value] : params) {
    const std::string what = "planner parameter '" + key + "' = '" + value + "'";
    if (name == "irrt") throw std::invalid_argument(what + ": irrt takes its parameters from PlanOptions::irrt");
    if (key == "range") throw std::invalid_argument(what + ": set PlanOptions::range instead");
    if (!planner.params().hasParam(key)) {
      std::vector<std::string> known;
      planner.params().getParamNames(known);
      std::string list;
      for (const std::string& k : known)
        if (k != "range") list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument(what + ": " + name + " has no such parameter (it has: " +
                                  (list.empty() ? "none besides range" : list) + ")");
    }
    bool accepted = false;
    try {  // OMPL converts the text with std::stod and friends, which throw on junk
      accepted = planner.params().setParam(key, value);
    } catch (const std::exception&) {
    }
    if (!accepted) throw std::invalid_argument(what + ": " + name + " refused the value");
  }
}

}  // namespace

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si, const PlanOptions& options,
                           std::uint32_t seed) {
  ob::PlannerPtr planner;
  if (name == "irrt") {
    planner = std::make_shared<TreeCounted<IRRTConnect>>(seed, true, si, options.irrt);
  } else {
    const auto it = plannerRegistry().find(name);
    if (it == plannerRegistry().end())
      throw std::invalid_argument("unknown planner '" + name + "' (known: " + plannerNames() + ")");
    planner = it->second(si, seed);
  }
  // Unset: the planner keeps its own default (OMPL's SelfConfig picks it in setup()). Set
  // once per planner build, through the parameter set as for every planner (17 digits: exact).
  if (options.range && planner->params().hasParam("range"))
    planner->params().setParam("range", detail::formatNumber(*options.range, 17));
  setPlannerParams(name, *planner, options.plannerParams);
  return planner;
}

PlannerHooks* hooks(const ob::PlannerPtr& planner) { return dynamic_cast<PlannerHooks*>(planner.get()); }

og::SimpleSetupPtr makeSimpleSetup(const PlanProblem& problem, const PlanOptions& options) {
  const std::string name = checkedPlannerName(options);
  const CheckerPtr checker = problemChecker(problem, options);
  detail::Endpoints ends;
  PlanResult rejected;
  if (!detail::resolveEndpoints(*checker, options.clearanceFloor, problem.start,
                                problem.goal ? &*problem.goal : nullptr,
                                problem.goalPosition ? &*problem.goalPosition : nullptr, ends, rejected))
    throw std::invalid_argument(rejected.message);
  const SpaceParts parts = makeSpaceInformation(checker, options.clearanceFloor, options.seed);
  auto setup = std::make_shared<og::SimpleSetup>(parts.si);
  detail::ProblemLoader(parts.si).load(*parts.space, ends.start, ends.goals, *setup->getProblemDefinition());
  setup->setPlanner(makePlanner(name, parts.si, options, options.seed));
  return setup;
}

}  // namespace ccplan::ompl_setup
