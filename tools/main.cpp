// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo: one binary, one subcommand per step of the method.
#include "cli_common.hpp"
#include "commands.hpp"

#include <catageo/io.hpp>
#include <catageo/version.hpp>

#include <algorithm>
#include <cctype>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace catageo::cli;

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// " (did you mean X?)" for the name nearest to `word`, if it is near.
std::string suggestion(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  size_t best_distance = 3;
  for (const std::string& n : names) {
    const size_t d = editDistance(word, n);
    if (d < best_distance) best = n, best_distance = d;
  }
  return best.empty() ? "" : " (did you mean " + best + "?)";
}

std::vector<std::string> optionNames(const CLI::App& sub) {
  std::vector<std::string> names;
  for (const CLI::Option* o : sub.get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}

// What CLI11 reports badly, in one line with the command's name: a missing
// or unknown command, and an option the command does not have (CLI11 takes
// it, and the word after it, for positional arguments when the command has
// one, then complains about something else). Returns the message, or "".
std::string checkWords(CLI::App& app, int argc, char** argv, std::string& command) {
  std::vector<std::string> commands;
  for (const CLI::App* s : app.get_subcommands([](CLI::App*) { return true; })) commands.push_back(s->get_name());
  std::string list;
  for (const std::string& c : commands) list += (list.empty() ? "" : ", ") + c;
  if (argc < 2) return "no command given (" + list + ")";
  const std::string first = argv[1];
  if (first == "--help" || first == "-h" || first == "--version") return "";
  if (first.size() > 1 && first[0] == '-') return "unknown option '" + first + "' (commands: " + list + ")";
  if (std::find(commands.begin(), commands.end(), first) == commands.end())
    return "unknown command '" + first + "'" + suggestion(first, commands) + " (commands: " + list + ")";
  command = first;
  CLI::App* sub = app.get_subcommand(first);
  const std::vector<std::string> names = optionNames(*sub);
  for (int i = 2; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;  // positional arguments only from here
    const bool is_long = word.size() > 2 && word[0] == '-' && word[1] == '-';
    const bool is_short = word.size() > 1 && word[0] == '-' && std::isalpha(static_cast<unsigned char>(word[1]));
    if (!is_long && !is_short) continue;  // a value: "-", "-5,10"
    const std::string name = is_long ? word.substr(0, word.find('=')) : word.substr(0, 2);
    if (std::find(names.begin(), names.end(), name) == names.end())
      return "unknown option '" + name + "'" + suggestion(name, names);
  }
  return "";
}

void usageError(const std::string& command, const std::string& message) {
  const std::string name = command.empty() ? "catageo" : "catageo " + command;
  std::cerr << name << ": " << message << "; see '" << name << " --help'" << std::endl;
}

}  // namespace

int main(int argc, char** argv) {
  catageo::installInterruptCleanup();
  CLI::App app{"catageo: geodesics, free space and safe paths in catadioptric images."};
  app.footer(std::string("'catageo COMMAND --help' describes each command.\n\nExit codes: ") + kExitCodes +
             ".\n\nExamples:\n"
             "  $ catageo camera --calib C.yaml\n"
             "  $ catageo freespace frame.png --calib C.yaml -o free.png\n"
             "  $ catageo run frame.png --calib C.yaml --start 558,190 --goal 213,276 --outdir out");
  const std::string version = std::string("catageo ") + CATAGEO_VERSION_STRING;
  app.set_version_flag("--version", version);
  app.require_subcommand(1, 1);

  // Each subcommand's callback runs its action and stores the exit code.
  int exit_code = kOk;
  addCameraCommand(app, exit_code);
  addDistanceCommand(app, exit_code);
  addFreeSpaceCommand(app, exit_code);
  addPlanCommand(app, exit_code);
  addViewCommands(app, exit_code);
  addMapCommand(app, exit_code);
  addRunCommand(app, exit_code);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) sub->set_version_flag("--version", version);

  std::string command;
  const std::string bad = checkWords(app, argc, argv, command);
  if (!bad.empty()) {
    usageError(command, bad);
    return kUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help, --version
      app.exit(e);
      std::cout.flush();
      return std::cout ? kOk : kCannotCreate;
    }
    usageError(command, e.what());
    return kUsage;
  }
  // Whatever a command printed must have reached stdout.
  std::cout.flush();
  if (exit_code == kOk && !std::cout) {
    error(command, "stdout: write failed");
    return kCannotCreate;
  }
  return exit_code;
}
