#pragma once
// Reading an input file (scene, robot description, cable-command table) in bounded time and
// memory: only a regular file is read (a FIFO, terminal or device would block or never end),
// checked on the opened descriptor itself, and at most maxBytes of it. Internal to the library.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace ccplan::detail {

/** \brief The whole of a regular file of at most maxBytes. Throws std::runtime_error with
 *  "path: what" (no such file, a directory, not a regular file, too large, read error); what
 *  names the kind of file ("scene file", "robot file", ...). */
std::string readRegularFile(const std::string& path, std::size_t maxBytes, const std::string& what);

}  // namespace ccplan::detail
