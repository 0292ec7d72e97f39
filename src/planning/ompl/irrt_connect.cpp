#include "ccplan/planning/ompl/irrt_connect.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Exception.h>

#include "ccplan/kinematics/robot.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ccplan {

namespace {

/** D_q of the step prior: sum of |differences|, phi (odd coordinates) along the shorter arc. */
double stepPriorDistance(const ob::State* a, const ob::State* b, unsigned dim) {
  const double* x = a->as<ob::RealVectorStateSpace::StateType>()->values;
  const double* y = b->as<ob::RealVectorStateSpace::StateType>()->values;
  double s = 0.0;
  for (unsigned i = 0; i < dim; ++i) s += (i % 2 == 0) ? std::abs(y[i] - x[i]) : std::abs(angleDiff(x[i], y[i]));
  return s;
}

void checkOptions(const IRRTOptions& s) {
  if (!(s.delta > 0.0) || !std::isfinite(s.delta)) throw std::invalid_argument("IRRT-Connect: delta must be > 0");
  if (!std::isfinite(s.t1) || !std::isfinite(s.t2) || s.t2 < 0.0 || s.t1 < s.t2)
    throw std::invalid_argument("IRRT-Connect: thresholds must satisfy 0 <= t2 <= t1");
  if (s.multipliers.empty()) throw std::invalid_argument("IRRT-Connect: no step multipliers");
  for (std::size_t i = 0; i < s.multipliers.size(); ++i) {
    if (!(s.multipliers[i] > 0.0) || !std::isfinite(s.multipliers[i]))
      throw std::invalid_argument("IRRT-Connect: step multipliers must be > 0");
    if (i > 0 && !(s.multipliers[i] > s.multipliers[i - 1]))
      throw std::invalid_argument("IRRT-Connect: step multipliers must increase");
  }
}

/** Change 4's scan from waypoint fixed: the first waypoint, from the goal backwards, that a
 *  certified motion joins to it, or fixed + 1 when none further is (the caller vouches for
 *  that tree edge). directRefused: the motion from the first waypoint to the last is known to
 *  collide (the planner tried it first), so it is not checked again. */
std::size_t farthestVisible(const ob::SpaceInformation& si, const std::vector<const ob::State*>& path,
                            std::size_t fixed, bool directRefused) {
  for (std::size_t j = path.size() - 1; j > fixed + 1; --j)
    if (!(directRefused && fixed == 0 && j == path.size() - 1) && si.checkMotion(path[fixed], path[j])) return j;
  return fixed + 1;
}

}  // namespace

IRRTConnect::IRRTConnect(const ob::SpaceInformationPtr& si, const IRRTOptions& options)
    : og::RRTConnect(si, false), options_(options) {
  checkOptions(options_);
  setName("IRRTConnect");
  // Every tunable is an OMPL parameter, so OMPL's benchmark tools and parameter files see it.
  Planner::declareParam<double>("delta", this, &IRRTConnect::setDelta, &IRRTConnect::getDelta, "0.01:0.01:3.");
  Planner::declareParam<double>("t1", this, &IRRTConnect::setT1, &IRRTConnect::getT1, "0.:0.1:20.");
  Planner::declareParam<double>("t2", this, &IRRTConnect::setT2, &IRRTConnect::getT2, "0.:0.1:20.");
  Planner::declareParam<std::string>("multipliers", this, &IRRTConnect::setMultipliers, &IRRTConnect::getMultipliers);
  Planner::declareParam<bool>("step_prior", this, &IRRTConnect::setStepPrior, &IRRTConnect::getStepPrior, "0,1");
  Planner::declareParam<bool>("greedy_step", this, &IRRTConnect::setGreedyStep, &IRRTConnect::getGreedyStep, "0,1");
  Planner::declareParam<bool>("balance", this, &IRRTConnect::setBalance, &IRRTConnect::getBalance, "0,1");
  Planner::declareParam<bool>("prune", this, &IRRTConnect::setPrune, &IRRTConnect::getPrune, "0,1");
  Planner::declareParam<bool>("greedy_connect", this, &IRRTConnect::setGreedyConnect, &IRRTConnect::getGreedyConnect,
                              "0,1");
  Planner::declareParam<bool>("try_direct", this, &IRRTConnect::setTryDirect, &IRRTConnect::getTryDirect, "0,1");
  Planner::declareParam<bool>("lazy", this, &IRRTConnect::setLazy, &IRRTConnect::getLazy, "0,1");
  Planner::declareParam<bool>("largest_first", this, &IRRTConnect::setLargestFirst, &IRRTConnect::getLargestFirst,
                              "0,1");
}

IRRTConnect::~IRRTConnect() {
  for (ob::State* s : {candidate_, best_, sample_, grown_, probe_})
    if (s) si_->freeState(s);
}

void IRRTConnect::setOptions(const IRRTOptions& s) {
  checkOptions(s);
  options_ = s;
}

void IRRTConnect::setMultipliers(std::string text) {
  std::vector<double> m;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      m.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw ompl::Exception("IRRTConnect: multipliers: '" + item + "' is not a number");
    }
  }
  IRRTOptions s = options_;
  s.multipliers = m;
  try {
    checkOptions(s);
  } catch (const std::invalid_argument& e) {
    throw ompl::Exception(e.what());
  }
  options_ = s;
}

std::string IRRTConnect::getMultipliers() const {
  std::ostringstream os;
  for (std::size_t i = 0; i < options_.multipliers.size(); ++i) os << (i ? "," : "") << options_.multipliers[i];
  return os.str();
}

void IRRTConnect::setup() {
  og::RRTConnect::setup();
  checkOptions(options_);
  setRange(options_.delta);
  // lazy: where the validity test costs what a clearance does (annulus), a long edge is probed
  // by the certified march's own first evaluations; elsewhere by the cheaper validity test.
  const auto* certified = dynamic_cast<const CertifiedMotionValidator*>(si_->getMotionValidator().get());
  certified_ = certified && certified->checker()->validityGivesClearance() ? certified : nullptr;
}

void IRRTConnect::clear() {
  og::RRTConnect::clear();
  deferred_.clear();
  stats_ = IRRTStats{};
  rawPath_.clear();
}

IRRTConnect::Edge IRRTConnect::acceptEdge(bool startTree, const ob::State* from, const ob::State* to,
                                          MotionEnds& probes) {
  // As in RRTConnect: checkMotion assumes its first state valid, so the goal tree (grown
  // backwards) checks the new state first and the motion from it.
  const ob::State* a = startTree ? from : to;
  const ob::State* b = startTree ? to : from;
  if (options_.lazy && certified_) {
    // A short edge is certified now (its march is no longer than its probes would be); a long
    // one is probed as its march would start, and certified from there if a path uses it.
    const MotionCheck m = certified_->checkMotion(a, b, probes, MotionDepth::probeLong);
    return m.valid ? Edge::certified : m.probedOnly ? Edge::deferred : Edge::refused;
  }
  if (options_.lazy) return probedEdge(from, to) ? Edge::deferred : Edge::refused;
  const bool free = startTree ? si_->checkMotion(a, b) : (si_->isValid(a) && si_->checkMotion(a, b));
  return free ? Edge::certified : Edge::refused;
}

bool IRRTConnect::probedEdge(const ob::State* from, const ob::State* to) {
  // The points a long certified motion check probes first (motion/certified_motion.hpp): the
  // end, then the eighths in bisection order; here by the validity test alone.
  if (!si_->isValid(to)) return false;
  for (double t : {0.5, 0.25, 0.75, 0.125, 0.375, 0.625, 0.875}) {
    si_->getStateSpace()->interpolate(from, to, t, probe_);
    if (!si_->isValid(probe_)) return false;
  }
  return true;
}

void IRRTConnect::cutSubtree(TreeData& tree, Motion* m) {
  // The tree is rebuilt from the motions that stay, not edited by remove(): OMPL's GNAT finds
  // the element to remove by a nearest-neighbour query, which may name another motion at the
  // same state and leave this one in the tree after it is freed.
  listed_.clear();
  cut_.clear();
  tree->list(listed_);
  auto below = [m](const Motion* x) {
    for (; x; x = x->parent)
      if (x == m) return true;
    return false;
  };
  const auto firstCut = std::stable_partition(listed_.begin(), listed_.end(), [&](Motion* x) { return !below(x); });
  cut_.assign(firstCut, listed_.end());
  listed_.erase(firstCut, listed_.end());
  tree->clear();
  tree->add(listed_);
  deferred_.erase(std::remove_if(deferred_.begin(), deferred_.end(),
                                 [this](const Deferred& d) {
                                   return std::find(cut_.begin(), cut_.end(), d.motion) != cut_.end();
                                 }),
                  deferred_.end());
  for (Motion* x : cut_) {
    if (x->state) si_->freeState(x->state);
    delete x;
  }
}

std::vector<IRRTConnect::Deferred>::iterator IRRTConnect::deferredOf(const Motion* m) {
  return std::find_if(deferred_.begin(), deferred_.end(), [m](const Deferred& x) { return x.motion == m; });
}

bool IRRTConnect::certifyEdge(bool startSide, Motion* m) {
  const auto d = deferredOf(m);
  if (d == deferred_.end()) return true;
  // The direction acceptEdge checks: away from the root in the start tree, towards it in the
  // goal tree (grown backwards).
  const ob::State* a = startSide ? m->parent->state : m->state;
  const ob::State* b = startSide ? m->state : m->parent->state;
  const bool free =
      certified_ ? certified_->checkMotion(a, b, d->probes, MotionDepth::certify).valid : si_->checkMotion(a, b);
  if (!free) {
    ++stats_.refutedEdges;
    cutSubtree(startSide ? tStart_ : tGoal_, m);
    return false;
  }
  deferred_.erase(d);
  return true;
}

bool IRRTConnect::certifyPath(Motion* startMotion, Motion* goalMotion) {
  for (int side = 0; side < 2; ++side) {
    // Root to leaf: an edge nearer the root is shared by more of the tree.
    chain_.clear();
    for (Motion* m = side == 0 ? startMotion : goalMotion; m->parent; m = m->parent) chain_.push_back(m);
    for (auto it = chain_.rbegin(); it != chain_.rend(); ++it)
      if (!certifyEdge(side == 0, *it)) return false;
  }
  return true;
}

bool IRRTConnect::prunePathLazy(const std::vector<const ob::State*>& path, const std::vector<Motion*>& owners,
                                std::size_t startEdges, bool directRefused, std::vector<const ob::State*>& out) {
  // prunePath's scan, on a path whose deferred edges are not certified yet: a shortcut is
  // certified by checkMotion as always, and a tree edge only when the pruned path keeps it, so
  // the edges a shortcut passes by are never certified (their probes were all they cost).
  out.assign(1, path.front());
  std::size_t fixed = 0;
  while (fixed + 1 < path.size()) {
    const std::size_t next = farthestVisible(*si_, path, fixed, directRefused);
    if (next == fixed + 1 && !certifyEdge(fixed < startEdges, owners[fixed])) return false;
    if (next > fixed + 1)
      for (std::size_t e = fixed; e < next; ++e) stats_.bypassedEdges += deferredOf(owners[e]) != deferred_.end();
    out.push_back(path[next]);
    fixed = next;
  }
  return true;
}

og::RRTConnect::GrowState IRRTConnect::growGreedy(TreeData& tree, TreeGrowingInfo& tgi, Motion* rmotion, double eps,
                                                  const std::vector<double>& mult) {
  Motion* nmotion = tree->nearest(rmotion);
  const double d = si_->distance(nmotion->state, rmotion->state);
  bool any = false, reached = false;
  // lazy: whether the new edge waits for certification, and its probes when they are those of
  // the whole edge nmotion -> best_.
  bool deferEdge = false;
  MotionEnds edgeProbes;
  if (options_.largestFirst) {
    // Largest multiple first; the first whose whole motion from the tree is free wins. All
    // multiples at or beyond the sample are one candidate: the sample itself.
    for (std::size_t k = mult.size(); k-- > 0;) {
      const double step = mult[k] * eps;
      const bool reach = step >= d;
      if (reach && k + 1 < mult.size()) continue;  // the sample was already tried
      const ob::State* target = rmotion->state;
      if (!reach) {
        si_->getStateSpace()->interpolate(nmotion->state, rmotion->state, step / d, best_);
        target = best_;
      }
      MotionEnds probes;
      const Edge e = acceptEdge(tgi.start, nmotion->state, target, probes);
      if (e != Edge::refused) {
        if (reach) si_->copyState(best_, target);
        any = true;
        reached = reach;
        deferEdge = e == Edge::deferred;
        edgeProbes = probes;
        break;
      }
    }
  } else {
    // Change 2: test the multiples of eps in order along the same straight segment; each test
    // only checks the piece from the last accepted point, so the union is near -> candidate.
    const ob::State* prev = nmotion->state;
    for (double m : mult) {
      const double step = m * eps;
      const ob::State* target = rmotion->state;
      const bool reach = step >= d;
      if (!reach) {
        si_->getStateSpace()->interpolate(nmotion->state, rmotion->state, step / d, candidate_);
        target = candidate_;
      }
      MotionEnds probes;
      const Edge e = acceptEdge(tgi.start, prev, target, probes);
      if (e == Edge::refused) break;
      // The probes of a piece are those of the whole edge only when it is the first piece.
      edgeProbes = any ? MotionEnds{} : probes;
      deferEdge = deferEdge || e == Edge::deferred;
      // Swap instead of copying: best_ holds the last accepted candidate.
      if (reach)
        si_->copyState(best_, target);
      else
        std::swap(best_, candidate_);
      prev = best_;
      any = true;
      if (reach) {
        reached = true;
        break;
      }
    }
  }
  if (!any) return TRAPPED;
  auto* motion = new Motion(si_);
  si_->copyState(motion->state, best_);
  motion->parent = nmotion;
  motion->root = nmotion->root;
  tgi.xmotion = motion;
  tree->add(motion);
  if (deferEdge) deferred_.push_back({motion, edgeProbes});
  return reached ? REACHED : ADVANCED;
}

std::vector<const ob::State*> IRRTConnect::prunePath(const ob::SpaceInformationPtr& si,
                                                     const std::vector<const ob::State*>& path, bool directRefused) {
  if (path.size() <= 2) return path;
  std::vector<const ob::State*> out{path.front()};
  std::size_t fixed = 0;
  while (fixed + 1 < path.size()) {
    // The next waypoint is always visible (a tree edge joins them), so this ends.
    const std::size_t next = farthestVisible(*si, path, fixed, directRefused);
    out.push_back(path[next]);
    fixed = next;
  }
  return out;
}

ob::PlannerStatus IRRTConnect::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  auto* goal = dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get());
  if (!goal) {
    OMPL_ERROR("%s: Unknown type of goal", getName().c_str());
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  while (const ob::State* st = pis_.nextStart()) {
    auto* motion = new Motion(si_);
    si_->copyState(motion->state, st);
    motion->root = motion->state;
    tStart_->add(motion);
  }
  if (tStart_->size() == 0) {
    OMPL_ERROR("%s: Motion planning start tree could not be initialized!", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  if (!goal->couldSample()) {
    OMPL_ERROR("%s: Insufficient states in sampleable goal region", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }
  if (!sampler_) sampler_ = si_->allocStateSampler();

  // The first goal state, needed by the step prior before iterating.
  if (tGoal_->size() == 0) {
    if (const ob::State* st = pis_.nextGoal(ptc)) {
      auto* motion = new Motion(si_);
      si_->copyState(motion->state, st);
      motion->root = motion->state;
      tGoal_->add(motion);
    }
  }
  if (tGoal_->size() == 0) {
    OMPL_ERROR("%s: Unable to sample any valid states for goal tree", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }

  // Change 1: the step prior.
  std::vector<Motion*> roots;
  tStart_->list(roots);
  std::vector<Motion*> goals;
  tGoal_->list(goals);
  stats_ = IRRTStats{};
  stats_.dq = stepPriorDistance(roots.front()->state, goals.front()->state, si_->getStateDimension());
  double eps = options_.delta;
  if (options_.stepPrior) {
    if (stats_.dq >= options_.t1)
      eps = 2.0 * options_.delta;
    else if (stats_.dq >= options_.t2)
      eps = 1.6 * options_.delta;
  }
  stats_.eps = eps;

  // The candidates of change 2 in the extend and in the connect step (ablations: one step of
  // eps; connect without greediness: the largest multiple, as RRTConnect steps by its range).
  // Into members, whose storage a reused planner keeps: no allocation per solve.
  if (options_.greedyStep)
    extendMult_ = options_.multipliers;
  else
    extendMult_.assign(1, 1.0);
  if (!options_.greedyStep)
    connectMult_ = extendMult_;
  else if (options_.greedyConnect)
    connectMult_ = options_.multipliers;
  else
    connectMult_.assign(1, options_.multipliers.back());

  const unsigned dim = si_->getStateDimension();
  // The first motion pruning would check, start -> goal, is the refused direct one when the
  // path runs between the same two states.
  const auto directWasRefused = [this](const std::vector<const ob::State*>& states) {
    return states.front() == directRefused_.first && states.back() == directRefused_.second;
  };
  // raw: the path the trees gave; pruned: after change 4, when it has run already.
  auto finish = [&](const std::vector<const ob::State*>& raw, const std::vector<const ob::State*>* pruned) {
    stats_.rawPathNodes = raw.size();
    rawPath_.clear();
    for (const ob::State* s : raw)
      rawPath_.emplace_back(Eigen::Map<const Eigen::VectorXd>(s->as<ob::RealVectorStateSpace::StateType>()->values, dim));
    std::vector<const ob::State*> states =
        pruned ? *pruned : options_.prune ? prunePath(si_, raw, directWasRefused(raw)) : raw;
    stats_.prunedPathNodes = states.size();
    auto path = std::make_shared<og::PathGeometric>(si_);
    for (const ob::State* s : states) path->append(s);
    pdef_->addSolutionPath(path, false, 0.0, getName());
  };

  // The straight motion first: when it is free, no path is shorter and pruning would end there.
  directRefused_ = {nullptr, nullptr};
  if (options_.tryDirect && roots.size() == 1 && goals.size() == 1 &&
      goal->isStartGoalPairValid(roots.front()->state, goals.front()->state)) {
    if (si_->checkMotion(roots.front()->state, goals.front()->state)) {
      finish({roots.front()->state, goals.front()->state}, nullptr);
      return ob::PlannerStatus::EXACT_SOLUTION;
    }
    directRefused_ = {roots.front()->state, goals.front()->state};
  }

  if (!sample_) {
    candidate_ = si_->allocState();
    best_ = si_->allocState();
    sample_ = si_->allocState();
    grown_ = si_->allocState();
  }
  if (!probe_) {
    probe_ = si_->allocState();
    // Room for the trees of a typical solve, so that a reused planner rarely grows them.
    for (auto* v : {&chain_, &listed_, &cut_}) v->reserve(64);
    deferred_.reserve(64);
  }
  deferred_.clear();
  TreeGrowingInfo tgi{};
  tgi.xstate = grown_;
  Motion sample;
  sample.state = sample_;
  Motion* rmotion = &sample;
  ob::State* rstate = sample_;
  bool startTree = true;
  bool solved = false;

  while (!ptc) {
    TreeData& tree = startTree ? tStart_ : tGoal_;
    tgi.start = startTree;
    startTree = !startTree;
    TreeData& otherTree = startTree ? tStart_ : tGoal_;

    // More goal states (e.g. several IK branches) join the goal tree as in RRTConnect.
    if (pis_.getSampledGoalsCount() < tGoal_->size() / 2) {
      if (const ob::State* st = pis_.nextGoal()) {
        auto* motion = new Motion(si_);
        si_->copyState(motion->state, st);
        motion->root = motion->state;
        tGoal_->add(motion);
      }
    }

    sampler_->sampleUniform(rstate);
    ++stats_.iterations;

    GrowState gs = growGreedy(tree, tgi, rmotion, eps, extendMult_);
    if (gs != TRAPPED) {
      Motion* addedMotion = tgi.xmotion;
      // Connect: grow the other tree towards the new node until blocked or reached.
      if (gs != REACHED) si_->copyState(rstate, addedMotion->state);
      GrowState gsc = ADVANCED;
      tgi.start = startTree;
      while (gsc == ADVANCED && !ptc) gsc = growGreedy(otherTree, tgi, rmotion, eps, connectMult_);

      Motion* startMotion = startTree ? tgi.xmotion : addedMotion;
      Motion* goalMotion = startTree ? addedMotion : tgi.xmotion;
      if (gsc == REACHED && goal->isStartGoalPairValid(startMotion->root, goalMotion->root)) {
        // lazy: the path's deferred edges are certified now; a refuted one is cut from its
        // tree (with what grew from it) and the search goes on. With pruning, only the edges
        // the pruned path keeps (prunePathLazy, below).
        const bool pruneLazy = options_.lazy && options_.prune;
        if (options_.lazy && !pruneLazy && !certifyPath(startMotion, goalMotion)) {
          if (options_.balance) startTree = tStart_->size() <= tGoal_->size();
          continue;
        }
        // Both trees hold the meeting state; step one back on one side to avoid a duplicate.
        Motion* const meetStart = startMotion;
        Motion* const meetGoal = goalMotion;
        if (startMotion->parent)
          startMotion = startMotion->parent;
        else
          goalMotion = goalMotion->parent;
        connectionPoint_ = std::make_pair(startMotion->state, goalMotion ? goalMotion->state : nullptr);

        std::vector<const ob::State*> states;
        for (Motion* m = startMotion; m; m = m->parent) states.push_back(m->state);
        std::reverse(states.begin(), states.end());
        for (Motion* m = goalMotion; m; m = m->parent) states.push_back(m->state);
        if (pruneLazy) {
          // Each path edge is a tree motion's edge to its parent: the start tree's motions from
          // the root to the meeting, then the goal tree's from the meeting to its root.
          owners_.clear();
          for (Motion* m = meetStart; m->parent; m = m->parent) owners_.push_back(m);
          std::reverse(owners_.begin(), owners_.end());
          const std::size_t startEdges = owners_.size();
          for (Motion* m = meetGoal; m->parent; m = m->parent) owners_.push_back(m);
          if (!prunePathLazy(states, owners_, startEdges, directWasRefused(states), pruned_)) {
            if (options_.balance) startTree = tStart_->size() <= tGoal_->size();
            continue;
          }
        }
        finish(states, pruneLazy ? &pruned_ : nullptr);
        solved = true;
        break;
      }
    }
    // Change 3: balance, grow the smaller tree next.
    if (options_.balance) startTree = tStart_->size() <= tGoal_->size();
  }

  return solved ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::TIMEOUT;
}

}  // namespace ccplan
