// avin: the command-line tool of AVIN-OMPL (generate datasets, plan, train, evaluate, benchmark).
#include <malloc.h>

#include <cstdio>
#include <iostream>

#include "avin/grid/error.h"
#include "commands.h"

int main(int argc, char **argv)
{
    // Large tensors (> 32 MB) would otherwise be fresh mmaps that page-fault on every allocation
    // (9x slower training on the reference platform; see docs/PERFORMANCE.md).
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);

    CLI::App app{"avin: Value Iteration Networks on Multiple Levels of Abstraction (AVIN) for OMPL.\n"
                 "Generate expert datasets, plan on maps, train and evaluate AVIN/VIN/HVIN networks."};
    app.require_subcommand(1);
    avin::cli::addGenerateCommand(app);
    avin::cli::addPlanCommand(app);
    avin::cli::addShowCommand(app);
#ifdef AVIN_HAVE_LEARNING
    avin::cli::addTrainCommand(app);
    avin::cli::addEvalCommand(app);
    avin::cli::addDaggerCommand(app);
    avin::cli::addCalibrateCommand(app);
#endif
    try
    {
        app.parse(argc, argv);
    }
    catch (const CLI::ParseError &e)
    {
        // --help is a "parse error" with status 0; every real one is bad input: status 2.
        return app.exit(e) == 0 ? 0 : 2;
    }
    catch (const avin::Error &e)
    {
        std::cerr << "avin: error: " << e.what() << "\n";
        return 2;
    }
    catch (const std::exception &e)
    {
        std::cerr << "avin: internal error: " << e.what() << "\n";
        return 3;
    }
    return 0;
}
