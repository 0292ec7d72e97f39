// The ccplan command line. Exit codes: 0 success, 1 no solution, 2 bad input (one line on
// stderr saying what is wrong).
#include <iostream>
#include <string>

#include "ccplan/version.hpp"
#include "cli_common.hpp"

int main(int argc, char** argv) {
  using namespace ccplan::cli;
  CLI::App app{"ccplan: collision-free C-space planning for cable-driven continuum manipulators"};
  app.set_version_flag("--version", ccplan::kVersion);
  app.require_subcommand(1);
  int exitCode = kSuccess;
  addKinematicsCommands(app, exitCode);
  addCheckCommands(app, exitCode);
  addPlanCommands(app, exitCode);
  addStreamCommands(app, exitCode);
  // With --json every outcome is one JSON object on stdout, bad input included: a script
  // reading the output never has to parse stderr.
  bool json = false;
  for (int i = 1; i < argc; ++i) json = json || std::string(argv[i]) == "--json";
  auto badInput = [&](const std::string& what, const std::string& status) {
    std::cerr << "ccplan: " << what << "\n";
    if (json) std::cout << nlohmann::json{{"status", status}, {"message", what}}.dump() << "\n";
    return kBadInput;
  };
  rejectEmptyValues(app);
  try {
    app.parse(argc, argv);
    checkStdout();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return badInput(e.what(), "invalid_input");
  } catch (const InputError& e) {
    return badInput(e.what(), e.status);
  } catch (const std::exception& e) {
    return badInput(e.what(), "invalid_input");
  }
  return exitCode;
}
