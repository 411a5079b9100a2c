// avin train / avin eval / avin dagger: the learning layer's tools (built only with LibTorch).
#ifdef AVIN_HAVE_LEARNING
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "avin/data/dataset.h"
#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/learning/dagger.h"
#include "avin/learning/evaluator.h"
#include "avin/learning/model.h"
#include "avin/learning/trainer.h"
#include "commands.h"

namespace avin::cli
{
    void addTrainCommand(CLI::App &app)
    {
        struct Opts
        {
            learning::TrainOptions t;
            std::string arch = "AVIN2D";
            int size = 32, k = 0, levels = 0, features = 150;
            bool noResume = false;
            std::string footprintContext;
            double budgetMinutes = 0;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand("train", "Train a VIN / HVIN / AVIN-2D / AVIN-SE2 network (RMSprop, fixed or cyclic lr, resumable)");
        cmd->add_option("--train", o->t.trainSet, "training dataset (.avds)")->required();
        cmd->add_option("--val", o->t.validationSet, "validation dataset (.avds)");
        cmd->add_option("--out", o->t.output, "model file to write (best validated model; card at <out>.json)")->required();
        cmd->add_option("--checkpoint", o->t.checkpoint, "checkpoint file (default <out>.ckpt)");
        cmd->add_flag("--no-resume", o->noResume, "start afresh even if the checkpoint exists");
        cmd->add_option("--arch", o->arch, "VIN | HVIN | AVIN2D | AVINSE2")->capture_default_str();
        cmd->add_option("--size", o->size, "input window S (cells)")->capture_default_str();
        cmd->add_option("--k", o->k, "Bellman iterations (0 = the paper's default for the arch and size)");
        cmd->add_option("--levels", o->levels, "levels (0 = paper default: 3, or 4 from S = 128)");
        cmd->add_option("--features", o->features, "hidden reward features")->capture_default_str();
        cmd->add_option("--epochs", o->t.epochs, "epoch limit")->capture_default_str();
        cmd->add_option("--cpu-budget-min", o->budgetMinutes, "stop after this many CPU minutes, summed over resumes (0 = none)");
        cmd->add_option("--batch", o->t.batchSize, "batch size")->capture_default_str();
        cmd->add_option("--lr", o->t.learningRate, "learning rate")->capture_default_str();
        cmd->add_option("--schedule", o->t.schedule, "fixed | cyclic (cosine, warm restarts)")->capture_default_str();
        cmd->add_option("--cycle-epochs", o->t.cycleEpochs, "cyclic: first cycle length")->capture_default_str();
        cmd->add_option("--validate-every", o->t.validateEvery, "epochs between validations")->capture_default_str();
        cmd->add_option("--val-envs", o->t.validationEnvironments, "validation environments used (0 = all)")
            ->capture_default_str();
        cmd->add_option("--checkpoint-min", o->t.checkpointMinutes, "minutes between checkpoints")->capture_default_str();
        cmd->add_option("--seed", o->t.seed, "seed (weights and sampling)")->capture_default_str();
        cmd->add_option("--threads", o->t.threads, "intra-op threads")->capture_default_str();
        cmd->add_option("--device", o->t.device, "cpu | cuda")->capture_default_str();
        cmd->add_option("--footprint-context", o->footprintContext,
                        "AVINSE2: true (default) | false: the reward module sees the footprint's reach around each "
                        "level's block (false: models and checkpoints written before this option)");
        cmd->add_option("--init-weights", o->t.initWeights,
                        "start from this model file's weights (same architecture and parameter shapes; ignored "
                        "when resuming a checkpoint)");
        cmd->add_option("--weight-average", o->t.weightAverageDecay,
                        "decay d of an exponential moving average of the weights after every step (beyond the "
                        "paper; e.g. 0.999): validation and the model file use the average; 0 = off")
            ->capture_default_str();
        cmd->add_option("--invalid-action-loss", o->t.invalidActionLossWeight,
                        "weight of an extra loss term, -log P(valid actions) at each sample's pose (beyond the "
                        "paper; e.g. 1): teaches which of the non-expert actions would collide; 0 = off")
            ->capture_default_str();
        cmd->add_option("--card-note", o->t.dataDescription,
                        "free text for the model card: how the data was made, the budget, what was cut vs the paper");
        cmd->callback([o]() {
            o->t.resume = !o->noResume;
            o->t.cpuBudgetSeconds = o->budgetMinutes * 60.0;
            auto cfg = learning::NetworkConfig::defaults(learning::parseArch(o->arch), o->size, o->levels);
            if (o->k > 0)
                cfg.K = o->k;
            cfg.features = o->features;
            if (!o->footprintContext.empty())
            {
                if (!cfg.isSE2())
                    throw InputError("--footprint-context", "", "applies to AVINSE2 only");
                if (o->footprintContext != "true" && o->footprintContext != "false")
                    throw InputError("--footprint-context", "", "'" + o->footprintContext + "' is not true or false");
                cfg.footprintContext = o->footprintContext == "true";
            }
            cfg.validate();
            o->t.network = cfg;
            const auto s = learning::train(o->t);
            char best[128] = "no validation (the model is the last epoch's)";
            if (s.bestEpoch >= 0)
                std::snprintf(best, sizeof best, "best epoch %d: success %.2f%%, accuracy %.2f%%", s.bestEpoch,
                              100 * s.bestSuccess, 100 * s.bestAccuracy);
            std::printf("trained %s: %d epochs, %.0f s CPU, %.0f s wall, %.0f samples/s; %s%s\nmodel: %s (card %s.json)\n",
                        learning::archName(cfg.arch).c_str(), s.epochsDone, s.cpuSeconds, s.wallSeconds, s.samplesPerSecond,
                        best, s.stoppedByBudget ? " (CPU budget reached)" : "", o->t.output.c_str(), o->t.output.c_str());
        });
    }

    namespace
    {
        /** The 2D move rule the models were trained under (their cards; a card without the entry
         *  predates it: no corner cutting). They must agree. */
        bool cardsMoveRule(const std::vector<std::string> &models)
        {
            const bool rule = learning::cardCornerCutting(models.front()).value_or(false);
            for (const auto &m : models)
                if (learning::cardCornerCutting(m).value_or(false) != rule)
                    throw InputError("--model", "",
                                     models.front() + " and " + m + " were trained under different 2D move rules "
                                     "(corner cutting): evaluate them separately, or give --corner-cutting");
            return rule;
        }

        /** A model evaluated in the other 2D world than its training data's is refused (its success
         *  there says nothing about the model): unless --cross-world. */
        void checkModelWorld(const std::string &model, bool dataCornerCutting, const std::string &source)
        {
            const std::optional<bool> rule = learning::cardCornerCutting(model);
            if (rule && *rule != dataCornerCutting)
                throw InputError(model + ".json", "dataset.corner_cutting",
                                 std::string("the model was trained ") + (*rule ? "with" : "without") +
                                     " corner cutting, but " + source + " is planned " +
                                     (dataCornerCutting ? "with" : "without") +
                                     " it (use data of the model's world, or --cross-world on purpose)");
        }
    }  // namespace

    void addEvalCommand(CLI::App &app)
    {
        struct Opts
        {
            std::vector<std::string> models;
            std::string dataset, map, scen, json, tasksCsv;
            learning::EvalOptions e;
            int maxTasks = 0;
            bool record = false;
            bool cornerCutting = false;
            bool crossWorld = false;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand("eval", "Evaluate models: accuracy, success, path difference, memory, planning time");
        cmd->add_option("--model", o->models, "model file(s)")->required();
        cmd->add_option("--data", o->dataset, "test dataset (.avds)");
        cmd->add_option("--map", o->map, "MovingAI .map (with --scen) instead of a dataset");
        cmd->add_option("--scen", o->scen, "MovingAI .scen");
        cmd->add_option("--max-tasks", o->maxTasks, "MovingAI: use at most this many scenario lines");
        auto *cc = cmd->add_flag("--corner-cutting", o->cornerCutting,
                                 "MovingAI: plan the tasks with corner cutting (default: the move rule in the models' "
                                 "cards, which must agree)");
        cmd->add_flag("--cross-world", o->crossWorld,
                      "evaluate models whose card names the other 2D move rule than the dataset's (default: refused)");
        cmd->add_option("--max-envs", o->e.maxEnvironments, "use at most this many environments (0 = all)");
        cmd->add_option("--timed", o->e.timedTasks, "paths rolled out one by one for the timing")->capture_default_str();
        cmd->add_option("--threads", o->e.threads, "intra-op threads")->capture_default_str();
        cmd->add_option("--json", o->json, "write the metrics as JSON");
        cmd->add_option("--tasks-csv", o->tasksCsv,
                        "write one CSV row per task and model: start, goal, expert and network first actions, "
                        "outcome, steps, cost");
        cmd->add_flag("--valid-actions-only", o->e.validActionsOnly,
                      "valid-action masking (beyond the paper): the policy chooses among the actions whose motion "
                      "is valid, so a rollout collides only when none is (default: the paper's protocol, the first "
                      "invalid action fails the task)");
        cmd->add_flag("--record", o->record,
                      "also write the metrics into each model's card (<model>.json, section \"test\", or "
                      "\"test_valid_actions_only\" with --valid-actions-only)");
        cmd->callback([o, cc]() {
            data::Dataset ds;
            std::string source;
            if (!o->dataset.empty())
            {
                ds = data::loadDataset(o->dataset);
                source = o->dataset;
            }
            else if (!o->map.empty() && !o->scen.empty())
            {
                const bool rule = cc->count() > 0 ? o->cornerCutting : cardsMoveRule(o->models);
                learning::MovingAIReport rep;
                ds = learning::datasetFromMovingAI(o->map, o->scen, o->maxTasks, rule, &rep);
                source = o->scen;
                std::printf("%s: %zu tasks (%s corner cutting%s); dropped %zu unreachable and %zu with start = goal; "
                            "%zu expert costs differ from the scenario's optimal length\n",
                            o->scen.c_str(), rep.tasks, rule ? "with" : "without",
                            cc->count() > 0 ? ", --corner-cutting" : ", from the models' cards", rep.unreachable,
                            rep.trivial, rep.lengthMismatch);
            }
            else
                throw InputError("avin eval", "", "give --data, or --map and --scen");
            if (!o->crossWorld)
                for (const auto &path : o->models)
                    checkModelWorld(path, ds.cornerCutting, source);
            nlohmann::json out;
            out["data"] = source;
            out["valid_actions_only"] = o->e.validActionsOnly;
            if (o->e.validActionsOnly)
                std::printf("valid-action masking: the policy chooses among the valid motions (not the paper's protocol)\n");
            std::ostringstream csv;
            csv.precision(12);  // costs are sums of 1 and sqrt(2): keep them exact enough to compare
            csv << "model,environment,task,start_x,start_y,start_h,goal_x,goal_y,goal_h,expert_actions,optimal_cost,"
                   "expert_first_action,network_first_action,outcome,steps,cost,collision\n";
            std::printf("%-28s %8s %9s %9s %10s %10s %9s %9s\n", "model", "tasks", "accuracy", "success", "path diff",
                        "(sum form)", "time ms", "RSS MiB");
            for (const auto &path : o->models)
            {
                const auto model = learning::Model::load(path);
                const auto m = learning::evaluate(model, ds, o->e);
                std::printf("%-28s %8zu %8.1f%% %8.1f%% %9.2f%% %9.2f%% %9.2f %9.0f\n",
                            (learning::archName(model.config().arch) + " " + std::to_string(model.config().mapSize)).c_str(),
                            m.tasks, 100 * m.accuracy, 100 * m.success, 100 * m.pathDifference, 100 * m.pathDifferenceSum,
                            m.meanPlanningMs, m.peakRssMiB);
                std::printf("%-28s failures: %zu collisions (%zu at a blocked pose, %zu of the motion only), %zu step "
                            "limit, %zu oscillation\n",
                            "", m.outcomes[1], m.poseCollisions, m.motionCollisions, m.outcomes[2], m.outcomes[3]);
                nlohmann::json metrics = {{"model", path},
                                         {"arch", learning::archName(model.config().arch)},
                                         {"map_size", model.config().mapSize},
                                         {"tasks", m.tasks},
                                         {"accuracy", m.accuracy},
                                         {"success", m.success},
                                         {"path_difference", m.pathDifference},
                                         {"path_difference_sum_form", m.pathDifferenceSum},
                                         {"mean_planning_ms", m.meanPlanningMs},
                                         {"median_planning_ms", m.medianPlanningMs},
                                         {"timed_tasks", m.timedTasks},
                                         {"peak_rss_mib", m.peakRssMiB},
                                         {"outcomes",
                                          {{"success", m.outcomes[0]},
                                           {"collision", m.outcomes[1]},
                                           {"step_limit", m.outcomes[2]},
                                           {"oscillation", m.outcomes[3]}}},
                                         {"collisions",
                                          {{"at_a_blocked_pose", m.poseCollisions}, {"of_the_motion_only", m.motionCollisions}}}};
                out["models"].push_back(metrics);
                for (const auto &r : m.perTask)
                    csv << path << ',' << r.environment << ',' << r.task << ',' << r.start.x << ',' << r.start.y << ','
                        << r.start.h << ',' << r.goal.x << ',' << r.goal.y << ',' << r.goal.h << ',' << r.expertActions
                        << ',' << r.optimalCost << ',' << r.expertFirstAction << ',' << r.networkFirstAction << ','
                        << data::outcomeName(r.outcome) << ',' << r.steps << ',' << r.cost << ','
                        << learning::collisionName(r.collision) << '\n';
                if (o->record)
                {
                    // The card's "test" section: what this evaluation measured, on which data.
                    const std::string cardPath = path + ".json";
                    nlohmann::json card = nlohmann::json::parse(learning::readModelCardText(cardPath), nullptr, false);
                    if (card.is_discarded() || !card.is_object())
                        throw InputError(cardPath, "", "not a JSON model card");
                    metrics.erase("model");
                    metrics["data"] = source;
                    metrics["data_kind"] = data::kindName(ds.kind);
                    metrics["data_seed"] = ds.seed;
                    metrics["environments"] = o->e.maxEnvironments > 0
                                                  ? std::min<std::size_t>(ds.environments.size(), o->e.maxEnvironments)
                                                  : ds.environments.size();
                    metrics["valid_actions_only"] = o->e.validActionsOnly;
                    card[o->e.validActionsOnly ? "test_valid_actions_only" : "test"] = metrics;
                    writeFileAtomic(cardPath, card.dump(2) + "\n");
                }
            }
            if (!o->json.empty())
                writeFileAtomic(o->json, out.dump(2) + "\n");
            if (!o->tasksCsv.empty())
                writeFileAtomic(o->tasksCsv, csv.str());
        });
    }

    void addDaggerCommand(CLI::App &app)
    {
        struct Opts
        {
            std::string model, dataset, output;
            learning::DaggerOptions d;
            bool progress = false;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand(
            "dagger", "Dataset aggregation (beyond the paper): the expert relabels poses the model's rollouts reach");
        cmd->footer("Rolls the model out on every task of --data (the paper's protocol). For each failed or suboptimal\n"
                    "rollout, up to --states-per-task poses (where it ended, then poses off the expert's path) become\n"
                    "new tasks: the same map and goal, the expert's optimal path from that pose. Writes the input's\n"
                    "environments followed by the new ones; train on the output with avin train --train.");
        cmd->add_option("--model", o->model, "model file")->required();
        cmd->add_option("--data", o->dataset, "dataset to roll out on (.avds; a training set)")->required();
        cmd->add_option("--out", o->output, "dataset to write (.avds)")->required();
        cmd->add_option("--states-per-task", o->d.statesPerTask, "new tasks per failed or suboptimal rollout")
            ->capture_default_str();
        cmd->add_option("--max-envs", o->d.maxEnvironments, "roll out on the first N environments only (0 = all)")
            ->capture_default_str();
        cmd->add_option("--seed", o->d.seed, "seed of the draw of off-path poses")->capture_default_str();
        cmd->add_option("--threads", o->d.threads, "intra-op threads")->capture_default_str();
        cmd->add_flag("--only-new", [o](std::int64_t) { o->d.keepOriginal = false; },
                      "write only the new environments, not the input's");
        cmd->add_flag("--progress", o->progress, "a progress line on stderr even when it is not a terminal");
        cmd->callback([o]() {
            if (o->output == o->dataset)
                throw InputError("--out", "", "must differ from --data (" + o->dataset + ")");
            const auto ds = data::loadDataset(o->dataset);
            const auto model = learning::Model::load(o->model);
            const bool draw = o->progress || stderrIsTerminal();
            if (draw)
                o->d.progress = [](std::size_t done, std::size_t total) {
                    std::fprintf(stderr, "\r  rolled out %zu / %zu tasks   ", done, total);
                };
            learning::DaggerSummary s;
            const auto out = learning::aggregateExpertStates(model, ds, o->d, &s);
            if (draw)
                std::fprintf(stderr, "\n");
            data::saveDataset(out, o->output);
            std::printf("%zu rollouts: %zu failed, %zu suboptimal; %zu poses added as new tasks (%zu unreachable, "
                        "skipped); %s: %zu environments, %zu tasks\n",
                        s.rollouts, s.failed, s.suboptimal, s.statesAdded, s.unreachable, o->output.c_str(),
                        out.environments.size(), out.numTasks());
        });
    }
}  // namespace avin::cli
#endif
