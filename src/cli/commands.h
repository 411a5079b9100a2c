#pragma once
// Subcommands of the `avin` tool. Each add*Command registers its CLI11 subcommand and the
// callback that runs it; the callbacks throw avin::Error on bad input (main prints it, exit 2).
#include <CLI/CLI.hpp>

namespace avin::cli
{
    void addGenerateCommand(CLI::App &app);
    void addPlanCommand(CLI::App &app);
    void addShowCommand(CLI::App &app);
#ifdef AVIN_HAVE_LEARNING
    void addTrainCommand(CLI::App &app);
    void addEvalCommand(CLI::App &app);
    void addDaggerCommand(CLI::App &app);
    void addCalibrateCommand(CLI::App &app);
#endif

    /** True when stderr is a terminal (progress lines are drawn only then, or when forced). */
    bool stderrIsTerminal();
    /** "12.3 s", "4 min 05 s", "1 h 02 min". */
    std::string formatDuration(double seconds);
}  // namespace avin::cli
