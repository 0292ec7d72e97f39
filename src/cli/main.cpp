// The ccplan command line. Exit codes: 0 success, 1 no solution, 2 bad input (one line on
// stderr saying what is wrong).
#include <iostream>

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "ccplan: " << e.what() << "\n";
    return kBadInput;
  } catch (const InputError& e) {
    std::cerr << "ccplan: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ccplan: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ccplan: " << e.what() << "\n";
    return kBadInput;
  }
  return exitCode;
}
