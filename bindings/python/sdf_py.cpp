/** \file sdf_py.cpp
 *  \brief Python bindings of the distance-field checker (C++ SdfChecker, collision/sdf_checker.hpp):
 *  ccplan.SdfChecker and its options; make_checker(scene, "sdf") and plan(checker="sdf")
 *  reach it by name. */
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "ccplan/collision/sdf_checker.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

void bindSdf(py::module_& m) {
  using namespace ccplan;
  py::class_<SdfOptions>(m, "SdfOptions", "Options of the distance grid (C++ SdfOptions).")
      .def(py::init<>())
      .def_readwrite("cell", &SdfOptions::cell, "grid spacing h, mm")
      .def_readwrite("band", &SdfOptions::band, "samples are min(distance, band), mm")
      .def_readwrite("cache_dir", &SdfOptions::cacheDir,
                     "on-disk cache directory ('' = $CCPLAN_CACHE_DIR, $XDG_CACHE_HOME/ccplan or ~/.cache/ccplan)")
      .def_readwrite("disk_cache", &SdfOptions::diskCache)
      .def_readwrite("threads", &SdfOptions::threads, "build threads, 0 = all cores");

  py::class_<SdfChecker, Checker, std::shared_ptr<SdfChecker>>(
      m, "SdfChecker",
      "Certified distance-field checker (C++ SdfChecker): exact cavity, 3-D obstacles from a cached grid; "
      "clearance never above the exact one and 1-Lipschitz in the sphere centres.")
      .def(py::init([](const BodyModel& body, const Scene& scene, double cell, double band, const std::string& cacheDir,
                       bool diskCache, int threads) {
             SdfOptions o;
             o.cell = cell;
             o.band = band;
             o.cacheDir = cacheDir;
             o.diskCache = diskCache;
             o.threads = threads;
             py::gil_scoped_release release;
             return std::make_shared<SdfChecker>(body, scene, o);
           }),
           "body"_a, "scene"_a, py::kw_only(), "cell"_a = 3.0, "band"_a = 160.0, "cache_dir"_a = "",
           "disk_cache"_a = true, "threads"_a = 0)
      .def_property_readonly("options", &SdfChecker::options)
      .def_property_readonly("interpolation_error", &SdfChecker::interpolationError, "h sqrt(3)/2, mm")
      .def_property_readonly("lipschitz", &SdfChecker::lipschitz,
                             "the largest slope bound L(level) of the rescaling phi, in [1, sqrt(3)]")
      .def_property_readonly("grid_source", [](const SdfChecker& c) { return c.gridInfo().source; },
                             "'built', 'disk' or 'memory'")
      .def_property_readonly("grid_seconds", [](const SdfChecker& c) { return c.gridInfo().seconds; })
      .def_property_readonly("grid_file", [](const SdfChecker& c) { return c.gridInfo().file; })
      .def_property_readonly("grid_bytes", [](const SdfChecker& c) { return c.grid() ? c.grid()->bytes() : 0; })
      .def_property_readonly("grid_shape",
                             [](const SdfChecker& c) {
                               return c.grid() ? py::make_tuple(c.grid()->nx(), c.grid()->ny(), c.grid()->nz())
                                               : py::make_tuple(0, 0, 0);
                             })
      .def("sphere_obstacle_clearance", &SdfChecker::sphereObstacleClearance, "x"_a,
           "The per-sphere obstacle term for a centre x (mm), before the cavity terms.");
}
