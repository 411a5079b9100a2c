// avin calibrate: fits the value-to-cost-to-go calibration of a model (the ValueMap heuristic).
#ifdef AVIN_HAVE_LEARNING
#include <cstdio>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "commands.h"

namespace avin::cli
{
    void addCalibrateCommand(CLI::App &app)
    {
        struct Opts
        {
            std::string model, train, validation, out;
            int maxEnvs = 300, bins = 48, threads = 2;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand(
            "calibrate", "Fit a model's value -> cost-to-go calibration (for the ValueMap heuristic) on a 2D dataset");
        cmd->add_option("--model", o->model, "model file (.pt)")->required();
        cmd->add_option("--data", o->train, "2D dataset to fit on (.avds, e.g. the training set)")->required();
        cmd->add_option("--val", o->validation, "2D dataset to report the error on (e.g. the validation set)");
        cmd->add_option("--out", o->out, "calibration file to write (default: <model>.calib.json)");
        cmd->add_option("--max-envs", o->maxEnvs, "environments used (fit and validation)")->capture_default_str();
        cmd->add_option("--bins", o->bins, "quantile bins per level before the monotone fit")->capture_default_str();
        cmd->add_option("--threads", o->threads, "intra-op threads")->capture_default_str();
        cmd->callback([o]() {
            if (o->maxEnvs < 1)
                throw InputError("avin calibrate", "--max-envs", "must be >= 1");
            if (o->threads < 1 || o->threads > 1024)
                throw InputError("avin calibrate", "--threads", "must be in 1..1024, got " + std::to_string(o->threads));
            learning::Model::setThreads(o->threads);
            const auto model = learning::Model::load(o->model);
            const auto train = data::loadDataset(o->train);
            auto cal = learning::ValueCalibration::fit(model, train, o->maxEnvs, o->bins);
            cal.setModelDigest(learning::ValueCalibration::fileDigest(o->model));
            const std::string out = o->out.empty() ? o->model + ".calib.json" : o->out;
            auto report = [](const char *what, const learning::ValueCalibration::FitStats &s) {
                std::printf("%-11s %10zu samples  RMSE %.2f cells  mean |rel. error| %.1f%%  bias %+.2f cells\n", what,
                            s.samples, s.rmse, 100 * s.meanAbsRelError, s.meanBias);
            };
            report("fit", cal.fitStats());
            if (!o->validation.empty())
                report("validation", cal.evaluate(model, data::loadDataset(o->validation), o->maxEnvs));
            for (int l = 0; l < cal.levels(); ++l)
                std::printf("level %d: %zu knots, value %.3f .. %.3f -> cost %.1f .. %.1f cells\n", l + 1,
                            cal.curve(l).value.size(), cal.curve(l).value.front(), cal.curve(l).value.back(),
                            cal.curve(l).cost.front(), cal.curve(l).cost.back());
            cal.save(out);
            std::printf("wrote %s\n", out.c_str());
        });
    }
}  // namespace avin::cli
#endif
