// kickoff: the user's command line. Thin: parse flags, run a command, map its
// result to the exit code (0 ok, 2 bad input).
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/validate_command.h"

int main(int argc, char** argv) {
  CLI::App app{"kickoff: RoboCup 2D experiments at scale"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "kickoff 0.1.0");

  kickoff::cli::ValidateOptions validate;
  CLI::App* cmd_validate =
      app.add_subcommand("validate", "Check matchup batches (and the team registry and server profile)");
  cmd_validate->add_option("files", validate.batches, "Matchup batch files")->required();
  cmd_validate->add_option("--teams", validate.teams, "Team registry to check team names against");
  cmd_validate->add_option("--server", validate.server, "Server profile to check");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (*cmd_validate) {
    return kickoff::cli::RunValidate(validate, std::cout, std::cerr);
  }
  return 2;
}
