// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo: one binary, one subcommand per step of the method.
#include "cli_common.hpp"
#include "commands.hpp"

#include <catageo/io.hpp>
#include <catageo/version.hpp>

int main(int argc, char** argv) {
  using namespace catageo::cli;
  catageo::installInterruptCleanup();
  CLI::App app{"catageo: geodesics, free space and safe paths in catadioptric images.\n"
               "Exit codes: 0 ok, 3 no path, 64 usage, 65 bad data, 66 no input, 70 internal error, "
               "73 cannot create output."};
  app.set_version_flag("--version", std::string("catageo ") + CATAGEO_VERSION_STRING);
  app.require_subcommand(1, 1);

  // Each subcommand's callback runs its action and stores the exit code.
  int exit_code = kOk;
  addCameraCommand(app, exit_code);
  addDistanceCommand(app, exit_code);
  addFreeSpaceCommand(app, exit_code);
  addPlanCommand(app, exit_code);
  addViewCommands(app, exit_code);
  addRunCommand(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the usage error
    return code == 0 ? kOk : kUsage;
  }
  return exit_code;
}
