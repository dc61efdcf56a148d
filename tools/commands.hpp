// SPDX-License-Identifier: GPL-3.0-or-later
//
// The subcommands of catageo. Each adds itself to the app; its callback
// sets the exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace catageo::cli {

void addCameraCommand(CLI::App& app, int& exit_code);
void addDistanceCommand(CLI::App& app, int& exit_code);
void addFreeSpaceCommand(CLI::App& app, int& exit_code);
void addPlanCommand(CLI::App& app, int& exit_code);
void addViewCommands(CLI::App& app, int& exit_code);  // birdseye, panorama
void addMapCommand(CLI::App& app, int& exit_code);
void addRunCommand(CLI::App& app, int& exit_code);

}  // namespace catageo::cli
