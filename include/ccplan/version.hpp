#pragma once
/** \file version.hpp
 *  \brief The library version; its one source is CMake's project(VERSION), passed in as
 *  CCPLAN_VERSION. */
#ifndef CCPLAN_VERSION
#define CCPLAN_VERSION "unknown"
#endif

namespace ccplan {
inline constexpr const char* kVersion = CCPLAN_VERSION;
}  // namespace ccplan
