// libFuzzer target for the scene-file parser (tests/fuzz/CMakeLists.txt builds it with clang,
// -fsanitize=fuzzer,address,undefined). The contract under test is parseScene's in collision/scene.hpp:
// any byte string either parses or throws ccplan::SceneError whose message starts with the
// source name; anything else (another exception type, a sanitizer report, a hang) is a bug.
// A scene that parses must also survive the documented round trip
// parseScene(sceneToJson(s)).
//
// Relative mesh paths resolve against a private temporary directory holding a copy of
// scenes/meshes (so the seed corpus's mesh scenes load), never against the working directory.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

#include "ccplan/collision/scene.hpp"

#ifndef CCPLAN_FUZZ_MESH_DIR
#error "CCPLAN_FUZZ_MESH_DIR (the directory of mesh files copied into the base directory) must be defined"
#endif

namespace fs = std::filesystem;

namespace {

std::string g_baseDir = "/nonexistent/ccplan-fuzz";
bool g_verbose = false;  // CCPLAN_FUZZ_VERBOSE=1: print each input's outcome (for reproducers)
const std::string kSource = "fuzz.json";

void removeBaseDir() {
  std::error_code ec;
  fs::remove_all(g_baseDir, ec);
}

[[noreturn]] void bug(const char* what, const std::string& detail, const std::string& input) {
  std::fprintf(stderr, "fuzz_scene: %s: %s\ninput (%zu bytes): %s\n", what, detail.c_str(), input.size(),
               input.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_verbose = std::getenv("CCPLAN_FUZZ_VERBOSE") != nullptr;
  char tmpl[] = "/tmp/ccplan_fuzz_XXXXXX";
  if (const char* d = mkdtemp(tmpl)) {
    std::error_code ec;
    fs::copy(CCPLAN_FUZZ_MESH_DIR, fs::path(d) / "meshes", fs::copy_options::recursive, ec);
    if (ec) std::fprintf(stderr, "fuzz_scene: cannot copy %s: %s\n", CCPLAN_FUZZ_MESH_DIR, ec.message().c_str());
    g_baseDir = d;
    std::atexit(removeBaseDir);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ccplan::Scene scene;
  try {
    scene = ccplan::parseScene(text, g_baseDir, kSource);
  } catch (const ccplan::SceneError& e) {
    const std::string msg = e.what();
    if (msg.rfind(kSource + ": ", 0) != 0) bug("SceneError without the source name", msg, text);
    if (g_verbose) std::fprintf(stderr, "fuzz_scene: SceneError: %s\n", msg.c_str());
    return 0;
  } catch (const std::exception& e) {
    bug("not a SceneError", e.what(), text);
  } catch (...) {
    bug("not a SceneError", "(not a std::exception)", text);
  }
  // What the parser promises about mesh files: a .stl or .obj path the OS sees in full.
  for (const ccplan::Obstacle& o : scene.obstacles) {
    if (o.type != ccplan::Obstacle::Type::Mesh) continue;
    std::string ext = fs::path(o.meshFile).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (o.meshFile.find('\0') != std::string::npos || (ext != ".stl" && ext != ".obj") || !o.mesh)
      bug("mesh file not a loaded .stl/.obj path", o.meshFile, text);
  }
  // Round trip: the writer's output must parse again (mesh files are absolute paths by now).
  std::string again;
  try {
    again = ccplan::sceneToJson(scene);
    const ccplan::Scene back = ccplan::parseScene(again, "/nonexistent/ccplan-fuzz", "again.json");
    if (back.obstacles.size() != scene.obstacles.size() || back.cavity.has_value() != scene.cavity.has_value())
      bug("round trip changed the scene", again, text);
    if (g_verbose)
      std::fprintf(stderr, "fuzz_scene: parsed: cavity %s, %zu obstacles\n", scene.cavity ? "yes" : "no",
                   scene.obstacles.size());
  } catch (const std::exception& e) {
    bug("round trip failed", std::string(e.what()) + "\nwritten: " + again, text);
  }
  return 0;
}
