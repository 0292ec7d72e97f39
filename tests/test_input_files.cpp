// Every input file the library reads (scene, robot description, cable-command table) is read
// in bounded time: a FIFO, a directory or a device is refused at once with the loader's own
// error, never blocks (the FIFO here has no writer: reading it would wait forever).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include <sys/stat.h>

#include "ccplan/trajectory/cable_commands.hpp"
#include "ccplan/kinematics/robot_file.hpp"
#include "ccplan/collision/scene.hpp"

using namespace ccplan;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("ccplan-input-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

template <typename Error, typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<nothing thrown>";
}

}  // namespace

TEST(InputFiles, FifosDirectoriesAndDevicesAreRefusedWithoutBlocking) {
  TempDir dir;
  const std::string fifo = (dir.path / "pipe.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string folder = dir.path.string();
  for (const std::string& path : {fifo, std::string("/dev/zero")}) {
    EXPECT_NE(errorOf<SceneError>([&] { loadScene(path); }).find("not a regular file"), std::string::npos) << path;
    EXPECT_NE(errorOf<RobotFileError>([&] { loadRobot(path); }).find("not a regular file"), std::string::npos) << path;
    EXPECT_NE(errorOf<CableCommandsError>([&] { loadCableCommands(path); }).find("not a regular file"),
              std::string::npos)
        << path;
  }
  EXPECT_NE(errorOf<SceneError>([&] { loadScene(folder); }).find("is a directory"), std::string::npos);
  EXPECT_NE(errorOf<RobotFileError>([&] { loadRobot(folder); }).find("is a directory"), std::string::npos);
  EXPECT_NE(errorOf<CableCommandsError>([&] { loadCableCommands(folder); }).find("is a directory"), std::string::npos);
  const std::string missing = (dir.path / "missing.json").string();
  EXPECT_NE(errorOf<RobotFileError>([&] { loadRobot(missing); }).find("no such file"), std::string::npos);
}
