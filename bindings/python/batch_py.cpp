/** \file batch_py.cpp
 *  \brief Python bindings of batches (C++ planMany, planning/plan_many.hpp) and the pickling of what
 *  crosses a process boundary in a batch: Segment, Robot, Cavity, Obstacle, Scene and
 *  PlanResult. ccplan.plan_many (python/ccplan/batch.py) is the public entry; the plain
 *  settings structs (PlanProblem, PlanOptions, IRRTOptions) pickle there, field by field from
 *  their bound attributes.
 *
 *  A pickle carries the exact doubles of the C++ fields (the JSON files write degrees and
 *  roll-pitch-yaw, which round), and a mesh obstacle carries its triangles, so a worker on
 *  another machine needs no copy of the mesh file. A PlanResult pickles without its checker
 *  (a checker can be large and is rebuilt from the problem: plan_many does that, and
 *  PlanResult.with_checker attaches one). */
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "ccplan/planning/plan_many.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace {
using namespace ccplan;
using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/** The bound class of T, reopened to add methods (bindKinematics, bindCollision and bindPlan registered it). */
template <class T>
py::class_<T> bound(py::module_& m, const char* name) {
  return py::reinterpret_borrow<py::class_<T>>(m.attr(name));
}

void expectState(const py::tuple& t, std::size_t n, const char* what) {
  if (t.size() != n)
    throw std::invalid_argument(std::string("cannot unpickle ") + what + ": expected " + std::to_string(n) +
                                " fields, got " + std::to_string(t.size()) + " (pickled by another ccplan version?)");
}

Obstacle::Type typeFrom(const std::string& s) {
  try {
    return obstacleTypeFromName(s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("cannot unpickle Obstacle: ") + e.what());
  }
}

py::tuple obstacleState(const Obstacle& o) {
  py::object vertices = py::none(), triangles = py::none();
  if (o.mesh) {
    RowMatrixXd v(static_cast<Eigen::Index>(o.mesh->vertices.size()), 3);
    for (std::size_t i = 0; i < o.mesh->vertices.size(); ++i) v.row(static_cast<Eigen::Index>(i)) = o.mesh->vertices[i];
    RowMatrixXi f(static_cast<Eigen::Index>(o.mesh->triangles.size()), 3);
    for (std::size_t i = 0; i < o.mesh->triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) f(static_cast<Eigen::Index>(i), k) = o.mesh->triangles[i][static_cast<std::size_t>(k)];
    vertices = py::cast(v);
    triangles = py::cast(f);
  }
  return py::make_tuple(obstacleTypeName(o.type), o.name, Eigen::Vector3d(o.size), o.radius, o.length, o.meshFile, o.scale,
                        Eigen::Matrix4d(o.pose.matrix()), vertices, triangles);
}

Obstacle obstacleFrom(const py::tuple& t) {
  expectState(t, 10, "Obstacle");
  Obstacle o;
  o.type = typeFrom(t[0].cast<std::string>());
  o.name = t[1].cast<std::string>();
  o.size = t[2].cast<Eigen::Vector3d>();
  o.radius = t[3].cast<double>();
  o.length = t[4].cast<double>();
  o.meshFile = t[5].cast<std::string>();
  o.scale = t[6].cast<double>();
  o.pose.matrix() = t[7].cast<Eigen::Matrix4d>();
  if (!t[8].is_none()) {
    const auto v = t[8].cast<RowMatrixXd>();
    const auto f = t[9].cast<RowMatrixXi>();
    if (v.cols() != 3 || f.cols() != 3) throw std::invalid_argument("cannot unpickle Obstacle: mesh arrays must be (N, 3)");
    auto mesh = std::make_shared<Mesh>();
    for (Eigen::Index i = 0; i < v.rows(); ++i) mesh->vertices.emplace_back(v.row(i).transpose());
    for (Eigen::Index i = 0; i < f.rows(); ++i) {
      for (Eigen::Index k = 0; k < 3; ++k)
        if (f(i, k) < 0 || f(i, k) >= v.rows())
          throw std::invalid_argument("cannot unpickle Obstacle: triangle " + std::to_string(i) + " has a vertex index out of range");
      mesh->triangles.push_back({f(i, 0), f(i, 1), f(i, 2)});
    }
    o.mesh = std::move(mesh);
  }
  return o;
}

py::tuple metricsState(const PlanMetrics& m) {
  return py::make_tuple(m.iterations, m.treeNodes, m.leafNodes, m.pathNodesRaw, m.pathNodes, m.validityChecks,
                        m.motionChecks, m.clearanceEvaluations, m.planTimeS, m.pathLength, m.stepEps, m.graphCounted);
}

PlanMetrics metricsFrom(const py::tuple& t) {
  expectState(t, 12, "PlanMetrics");
  PlanMetrics m;
  m.iterations = t[0].cast<std::uint64_t>();
  m.treeNodes = t[1].cast<std::uint64_t>();
  m.leafNodes = t[2].cast<std::uint64_t>();
  m.pathNodesRaw = t[3].cast<std::uint64_t>();
  m.pathNodes = t[4].cast<std::uint64_t>();
  m.validityChecks = t[5].cast<std::uint64_t>();
  m.motionChecks = t[6].cast<std::uint64_t>();
  m.clearanceEvaluations = t[7].cast<std::uint64_t>();
  m.planTimeS = t[8].cast<double>();
  m.pathLength = t[9].cast<double>();
  m.stepEps = t[10].cast<double>();
  m.graphCounted = t[11].cast<bool>();
  return m;
}

py::tuple resultState(const PlanResult& r) {
  return py::make_tuple(static_cast<int>(r.status), r.message, r.planner, r.checker, r.obstaclesIgnored, r.robot,
                        r.seed, r.path, r.rawPath, r.goal, metricsState(r.metrics), r.reproducible);
}

PlanResult resultFrom(const py::tuple& t) {
  expectState(t, 12, "PlanResult");
  PlanResult r;
  const int status = t[0].cast<int>();
  if (status < 0 || status > static_cast<int>(PlanStatus::Interrupted))
    throw std::invalid_argument("cannot unpickle PlanResult: unknown status " + std::to_string(status));
  r.status = static_cast<PlanStatus>(status);
  r.message = t[1].cast<std::string>();
  r.planner = t[2].cast<std::string>();
  r.checker = t[3].cast<std::string>();
  r.obstaclesIgnored = t[4].cast<bool>();
  r.robot = t[5].cast<std::optional<Robot>>();
  r.seed = t[6].cast<std::uint32_t>();
  r.path = t[7].cast<std::vector<Eigen::VectorXd>>();
  r.rawPath = t[8].cast<std::vector<Eigen::VectorXd>>();
  r.goal = t[9].cast<Eigen::VectorXd>();
  r.metrics = metricsFrom(t[10].cast<py::tuple>());
  r.reproducible = t[11].cast<bool>();
  return r;
}

}  // namespace

void bindBatch(py::module_& m) {
  bound<Segment>(m, "Segment")
      .def(py::pickle(
          [](const Segment& s) {
            return py::make_tuple(s.bendingLength, s.rigidLength, s.holeAngles, s.cableRadius, s.thetaMin, s.thetaMax);
          },
          [](const py::tuple& t) {
            expectState(t, 6, "Segment");
            return Segment{t[0].cast<double>(), t[1].cast<double>(), t[3].cast<double>(),
                           t[2].cast<std::vector<double>>(), t[4].cast<double>(), t[5].cast<double>()};
          }))
      .def("__eq__", [](const Segment& a, const Segment& b) { return a == b; }, py::is_operator())
      .def("__hash__", [](const Segment& s) { return py::hash(py::make_tuple(s.bendingLength, s.rigidLength)); });

  bound<Robot>(m, "Robot")
      .def(py::pickle([](const Robot& r) { return py::make_tuple(r.segments(), r.bodyRadius()); },
                      [](const py::tuple& t) {
                        expectState(t, 2, "Robot");
                        return Robot(t[0].cast<std::vector<Segment>>(), t[1].cast<double>());
                      }))
      .def("__eq__", [](const Robot& a, const Robot& b) { return a == b; }, py::is_operator(),
           "Same geometry and limits (C++ operator==)")
      .def("__hash__", [](const Robot& r) { return py::hash(py::make_tuple(r.numSegments(), r.totalLength(), r.bodyRadius())); });

  bound<Cavity>(m, "Cavity")
      .def(py::pickle(
          [](const Cavity& c) {
            return py::make_tuple(Eigen::Vector2d(c.center), c.shellRadius, c.conductorRadius, c.dangerThreshold);
          },
          [](const py::tuple& t) {
            expectState(t, 4, "Cavity");
            return Cavity{t[0].cast<Eigen::Vector2d>(), t[1].cast<double>(), t[2].cast<double>(), t[3].cast<double>()};
          }))
      .def("__eq__", [](const Cavity& a, const Cavity& b) { return a == b; }, py::is_operator());

  bound<Obstacle>(m, "Obstacle")
      .def(py::pickle(&obstacleState, &obstacleFrom))
      .def("__eq__", [](const Obstacle& a, const Obstacle& b) { return a == b; }, py::is_operator(),
           "Same shape, pose and name; meshes compare by their triangles");

  bound<Scene>(m, "Scene")
      .def(py::pickle(
          [](const Scene& s) {
            py::list obstacles;
            for (const Obstacle& o : s.obstacles) obstacles.append(obstacleState(o));
            return py::make_tuple(s.cavity, obstacles, s.source);
          },
          [](const py::tuple& t) {
            expectState(t, 3, "Scene");
            Scene s;
            s.cavity = t[0].cast<std::optional<Cavity>>();
            for (const py::handle o : t[1].cast<py::list>()) s.obstacles.push_back(obstacleFrom(o.cast<py::tuple>()));
            s.source = t[2].cast<std::string>();
            return s;
          }))
      .def("__eq__", [](const Scene& a, const Scene& b) { return a == b; }, py::is_operator(),
           "Same cavity and obstacles (the source label is not compared)");

  bound<PlanResult>(m, "PlanResult")
      .def(py::pickle(&resultState, &resultFrom))
      .def(
          "with_checker",
          [](const PlanResult& r, const std::shared_ptr<Checker>& checker) {
            if (!checker) throw std::invalid_argument("with_checker: checker is None");
            if (r.robot && checker->robot() != *r.robot)
              throw std::invalid_argument("with_checker: the checker is for another robot than the plan's");
            if (!r.checker.empty() && checker->name() != r.checker)
              throw std::invalid_argument("with_checker: the plan was certified by '" + r.checker +
                                          "', not by '" + checker->name() + "'");
            PlanResult out = r;
            out.collisionChecker = checker;
            return out;
          },
          "checker"_a,
          "A copy carrying checker as its collision_checker (a pickled result carries none); the checker must "
          "have the plan's robot and checker name.");

  m.def(
      "problem_checker",
      [](const PlanProblem& problem, const PlanOptions& options) {
        return std::const_pointer_cast<Checker>(problemChecker(problem, options));
      },
      "problem"_a, py::arg_v("options", PlanOptions{}, "PlanOptions()"),
      "The checker a problem describes, as plan() builds it (C++ problemChecker). Raises ValueError for a "
      "conflict.");

  m.def(
      "_plan_many",
      [](const std::vector<PlanProblem>& problems, std::vector<PlanOptions> options, unsigned threads) {
        // Python sees a signal only on its main thread, and planMany's own thread may finish its
        // share early: the batch runs beside this thread, which polls Ctrl-C until it ends, and
        // one signal stops every plan.
        auto stop = std::make_shared<std::atomic<bool>>(false);
        for (PlanOptions& o : options) o.interrupt = [stop] { return stop->load(std::memory_order_relaxed); };
        const std::function<bool()> ctrlC = pythonInterrupt();
        py::gil_scoped_release release;
        std::future<std::vector<PlanResult>> batch = std::async(std::launch::async, [&] {
          return options.size() == 1 ? planMany(problems, options.front(), threads)
                                     : planMany(problems, options, threads);
        });
        while (batch.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready)
          if (ctrlC()) *stop = true;
        return batch.get();
      },
      "problems"_a, "options"_a, "threads"_a = 0u,
      "C++ planMany; options: one shared PlanOptions in a list, or one per problem. Releases the GIL; Ctrl-C "
      "stops the whole batch (statuses 'interrupted'). Use ccplan.plan_many.");
}
