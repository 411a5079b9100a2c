#include "avin/learning/trainer.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/random.h"
#include "avin/learning/evaluator.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"
#include "model_impl.h"

namespace avin::learning
{
    namespace
    {
        double processCpuSeconds()
        {
            rusage u{};
            getrusage(RUSAGE_SELF, &u);
            return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
        }

        struct TaskRef
        {
            int env;
            int task;
        };

        /** Everything that must match for a checkpoint to be resumed. */
        std::string fingerprint(const TrainOptions &o)
        {
            std::ostringstream s;
            for (const auto &[k, v] : o.network.describe())
                s << k << '=' << v << ' ';
            s << "seed=" << o.seed << " batch=" << o.batchSize << " lr=" << o.learningRate << " schedule=" << o.schedule
              << " cycle=" << o.cycleEpochs << '/' << o.cycleGrowth << '/' << o.cycleDecay << '/' << o.minLearningRate
              << " reset=" << o.resetOptimizerOnRestart;
            if (o.weightAverageDecay > 0)  // runs without averaging keep the fingerprint they had before it
                s << " average=" << o.weightAverageDecay;
            if (o.invalidActionLossWeight > 0)
                s << " invalid_loss=" << o.invalidActionLossWeight;
            return s.str();
        }

        /** The training set a checkpoint was written with must be the one it resumes on. Checkpoints
         *  written before the record existed resume with a note (their options still had to match). */
        void checkCheckpointData(torch::serialize::InputArchive &a, const std::string &ckpt, const data::Dataset &train)
        {
            c10::IValue d;
            if (!a.try_read("train_data", d) || !d.isString())
            {
                std::fprintf(stderr, "note: %s predates the training-set record; its data cannot be checked\n",
                             ckpt.c_str());
                return;
            }
            if (d.toStringRef() != train.identity())
                throw InputError(ckpt, "train_data",
                                 "was written on other training data (" + d.toStringRef() + "); now: " + train.identity() +
                                     ". Resume on the same data or use another --checkpoint");
        }

        /** @p v printf-formatted with @p fmt (one numeric field of a history row). */
        std::string number(const char *fmt, double v)
        {
            char b[64];
            std::snprintf(b, sizeof b, fmt, v);
            return b;
        }

        /** The validation fields of a history row (",success,accuracy,path difference", or ",,,"). */
        std::string validationFields(const EvalMetrics *m)
        {
            if (!m)
                return ",,,";
            return "," + number("%.6f", m->success) + "," + number("%.6f", m->accuracy) + "," +
                   number("%.6f", m->pathDifference);
        }

        /** The exponential moving average of a network's parameters (TrainOptions::weightAverageDecay).
         *  Inactive (every call a no-op) with decay 0. */
        class WeightAverage
        {
        public:
            explicit WeightAverage(double decay) : decay_(decay) {}
            bool active() const
            {
                return !average_.empty();
            }
            void start(torch::nn::Module &net)
            {
                if (decay_ <= 0)
                    return;
                torch::NoGradGuard noGrad;
                for (const auto &p : net.parameters())
                    average_.push_back(p.detach().clone());
            }
            void update(torch::nn::Module &net)
            {
                if (!active())
                    return;
                torch::NoGradGuard noGrad;
                const auto params = net.parameters();
                for (std::size_t i = 0; i < params.size(); ++i)
                    average_[i].mul_(decay_).add_(params[i].detach(), 1.0 - decay_);
            }
            /// Exchanges the network's weights with the average (twice restores them).
            void swap(torch::nn::Module &net)
            {
                if (!active())
                    return;
                torch::NoGradGuard noGrad;
                auto params = net.parameters();
                for (std::size_t i = 0; i < params.size(); ++i)
                {
                    auto raw = params[i].detach().clone();
                    params[i].copy_(average_[i]);
                    average_[i].copy_(raw);
                }
            }
            void save(torch::serialize::OutputArchive &a) const
            {
                for (std::size_t i = 0; i < average_.size(); ++i)
                    a.write(std::to_string(i), average_[i]);
            }
            /// Reads what save() wrote for @p net's parameters (InputError naming @p source otherwise).
            void load(torch::serialize::InputArchive &a, torch::nn::Module &net, const std::string &source)
            {
                average_.clear();
                for (const auto &p : net.parameters())
                {
                    torch::Tensor t;
                    const std::string key = std::to_string(average_.size());
                    if (!a.try_read(key, t) || t.sizes() != p.sizes())
                        throw InputError(source, "weight_average", "tensor " + key + " is missing or has the wrong shape");
                    average_.push_back(t.to(p.device(), p.scalar_type()));
                }
            }

        private:
            double decay_;
            std::vector<torch::Tensor> average_;
        };

        /** Copies every parameter of @p from into the parameter of the same name and shape of @p to
         *  (InputError naming @p source otherwise). */
        void copyParameters(const torch::nn::Module &from, torch::nn::Module &to, const std::string &source)
        {
            const auto src = from.named_parameters();
            auto dst = to.named_parameters();
            if (src.size() != dst.size())
                throw InputError(source, "parameters",
                                 "has " + std::to_string(src.size()) + " parameter tensors, the network " + std::to_string(dst.size()));
            torch::NoGradGuard noGrad;
            for (const auto &p : src)
            {
                auto *target = dst.find(p.key());
                if (!target)
                    throw InputError(source, "parameters", "'" + p.key() + "' is not a parameter of the network");
                if (target->sizes() != p.value().sizes())
                    throw InputError(source, "parameters",
                                     "'" + p.key() + "' is " + detail::shapeText(p.value()) + ", the network's " +
                                         detail::shapeText(*target));
                target->copy_(p.value());
            }
        }

        /** Copies the weights of the model file @p path into @p impl's network: same architecture,
         *  the same parameter names and shapes (InputError naming the file otherwise). */
        void initialiseFrom(const std::string &path, Model::Impl &impl)
        {
            const Model source = Model::load(path);
            if (source.config().arch != impl.config.arch)
                throw InputError(path, "architecture",
                                 "is " + archName(source.config().arch) + ", the run trains " + archName(impl.config.arch));
            copyParameters(*source.impl()->net, *impl.net, path);
            std::fprintf(stderr, "initialised from %s\n", path.c_str());
        }

        /** One line of the training history (<out>.history.csv): the epoch's training figures, and
         *  the validation's when it ran (empty fields otherwise). */
        std::string historyRow(int epoch, double cpu, double wall, double lr, double loss, double acc,
                               const EvalMetrics *m)
        {
            return std::to_string(epoch) + "," + number("%.1f", cpu) + "," + number("%.1f", wall) + "," +
                   number("%.6g", lr) + "," + number("%.6f", loss) + "," + number("%.6f", acc) + validationFields(m);
        }

        constexpr const char *HISTORY_HEADER =
            "epoch,cpu_seconds,wall_seconds,learning_rate,loss,train_accuracy,val_success,val_accuracy,"
            "val_path_difference\n";

        std::string fmtDuration(double s)
        {
            char b[64];
            if (s < 60)
                std::snprintf(b, sizeof b, "%.0f s", s);
            else if (s < 3600)
                std::snprintf(b, sizeof b, "%.0f min", s / 60);
            else
                std::snprintf(b, sizeof b, "%.1f h", s / 3600);
            return b;
        }
    }  // namespace

    double scheduledLearningRate(const TrainOptions &o, int epoch, bool *restart)
    {
        if (restart)
            *restart = false;
        if (o.schedule == "fixed")
            return o.learningRate;
        // Cosine annealing with warm restarts: cycle c has length T_c = ceil(T_0 * growth^c) and starts
        // at lr_0 * decay^c; within a cycle lr = floor + (lr_c - floor) (1 + cos(pi e / T_c)) / 2.
        int start = 0;
        double len = o.cycleEpochs, lr0 = o.learningRate;
        for (;;)
        {
            const int T = static_cast<int>(std::ceil(len - 1e-9));
            if (epoch < start + T)
            {
                const int e = epoch - start;
                if (restart)
                    *restart = e == 0 && epoch > 0;
                const double floor = std::min(o.minLearningRate, lr0);
                return floor + (lr0 - floor) * 0.5 * (1.0 + std::cos(M_PI * e / T));
            }
            start += T;
            len = T * o.cycleGrowth;
            lr0 *= o.cycleDecay;
        }
    }


    TrainSummary train(const TrainOptions &o)
    {
        if (o.schedule != "fixed" && o.schedule != "cyclic")
            throw InputError("--schedule", "", "'" + o.schedule + "' is not fixed or cyclic");
        if (o.batchSize < 1 || o.batchSize > 65536)
            throw InputError("--batch", "", "must be in 1..65536");
        if (!(o.learningRate > 0) || o.cycleEpochs < 1 || !(o.cycleGrowth >= 1.0) || !(o.cycleDecay > 0))
            throw InputError("training options", "", "learning rate must be > 0, cycle length >= 1, growth >= 1, decay > 0");
        if (o.epochs < 1)
            throw InputError("--epochs", "", "must be >= 1, got " + std::to_string(o.epochs));
        if (!(o.cpuBudgetSeconds >= 0) || !std::isfinite(o.cpuBudgetSeconds))
            throw InputError("--cpu-budget-min", "", "must be >= 0 (0 = no budget)");
        if (o.validateEvery < 1)
            throw InputError("--validate-every", "", "must be >= 1 epoch, got " + std::to_string(o.validateEvery));
        if (o.validationEnvironments < 0)
            throw InputError("--val-envs", "", "must be >= 0 (0 = all), got " + std::to_string(o.validationEnvironments));
        if (!(o.checkpointMinutes >= 0) || !std::isfinite(o.checkpointMinutes))
            throw InputError("--checkpoint-min", "", "must be >= 0 (0 = after every epoch)");
        if (!(o.weightAverageDecay >= 0.0 && o.weightAverageDecay < 1.0))
            throw InputError("--weight-average", "", "must be in [0, 1) (0 = off), got " + std::to_string(o.weightAverageDecay));
        if (!(o.invalidActionLossWeight >= 0.0) || !std::isfinite(o.invalidActionLossWeight))
            throw InputError("--invalid-action-loss", "", "must be a finite weight >= 0 (0 = off), got " +
                                                            std::to_string(o.invalidActionLossWeight));
        if (o.threads < 1 || o.threads > 1024)
            throw InputError("--threads", "", "must be in 1..1024, got " + std::to_string(o.threads));
        if (o.output.empty())
            throw InputError("--out", "", "an output model path is required");
        o.network.validate();
        torch::Device device(torch::kCPU);
        if (o.device == "cuda")
        {
            if (!torch::cuda::is_available())
                throw InputError("--device", "", "cuda requested but this LibTorch has no CUDA device");
            device = torch::Device(torch::kCUDA);
        }
        else if (o.device != "cpu")
            throw InputError("--device", "", "'" + o.device + "' is not cpu or cuda");
        torch::set_num_threads(std::max(1, o.threads));

        const data::Dataset trainSet = data::loadDataset(o.trainSet);
        checkDatasetFitsNetwork(trainSet, o.network, o.trainSet);
        data::Dataset valSet;
        if (!o.validationSet.empty())
            valSet = data::loadDataset(o.validationSet);
        if (!o.validationSet.empty() && valSet.kind != trainSet.kind)
            throw InputError(o.validationSet, "kind", "differs from the training set's");
        if (!o.validationSet.empty() && valSet.cornerCutting != trainSet.cornerCutting)
            throw InputError(o.validationSet, "flags", std::string("corner cutting is ") + (valSet.cornerCutting ? "on" : "off") +
                                                           ", in the training set " + (trainSet.cornerCutting ? "on" : "off"));

        // Tasks with at least one action, and inverse action frequencies over all expert steps.
        const bool se2 = o.network.isSE2();
        const int numActions = o.network.numActions;
        std::vector<TaskRef> tasks;
        std::vector<double> counts(static_cast<std::size_t>(numActions), 0.0);
        for (int e = 0; e < static_cast<int>(trainSet.environments.size()); ++e)
            for (int t = 0; t < static_cast<int>(trainSet.environments[e].tasks.size()); ++t)
            {
                const auto &path = trainSet.environments[e].tasks[t].path;
                if (path.size() < 2)
                    continue;
                tasks.push_back({e, t});
                for (int a : data::pathActions(path, trainSet.kind, trainSet.numHeadings))
                    counts[static_cast<std::size_t>(a)] += 1;
            }
        if (tasks.empty())
            throw InputError(o.trainSet, "", "no training task has a path of two or more poses");
        double total = 0;
        for (double c : counts)
            total += c;
        std::vector<float> weights(static_cast<std::size_t>(numActions));
        for (std::size_t a = 0; a < weights.size(); ++a)
            weights[a] = counts[a] > 0 ? static_cast<float>(total / (numActions * counts[a])) : 1.0f;
        const auto classWeights = torch::tensor(weights).to(device);

        // The invalid-action loss's move rule is the rollout's (data::allowValidActions): the
        // dataset's corner-cutting rule in 2D, the lattice's motions in SE(2), one lattice per
        // training map, built when first sampled.
        const bool invalidLoss = o.invalidActionLossWeight > 0;
        data::RolloutOptions moveRule;
        moveRule.se2 = se2;
        moveRule.cornerCutting = trainSet.cornerCutting;
        MapLattices lattices;
        if (invalidLoss && se2)
            moveRule.motionValid = [&lattices, geometry = datasetLatticeGeometry(trainSet, o.trainSet)](
                                       const grid::OccupancyGrid &map, const data::Pose &p, int a) {
                auto &lattice = lattices[&map];
                if (!lattice)
                    lattice = std::make_unique<search::SE2LatticeEnvironment>(map, geometry);
                return lattice->motionValid(p.x, p.y, p.h, a);
            };

        Model model = Model::create(o.network, o.seed);
        auto impl = model.impl();
        impl->net->to(device);
        impl->device = device;
        impl->net->train();
        auto makeOptimizer = [&]() {
            return std::make_unique<torch::optim::RMSprop>(
                impl->net->parameters(), torch::optim::RMSpropOptions(o.learningRate).eps(1e-6).alpha(0.99));
        };
        auto optimizer = makeOptimizer();

        const std::string ckpt = o.checkpoint.empty() ? o.output + ".ckpt" : o.checkpoint;
        TrainSummary sum;
        std::string history;  // the rows of <out>.history.csv up to the current epoch (no header)
        const std::string historyFile = o.output + ".history.csv";
        int startEpoch = 0;
        double cpuBefore = 0, wallBefore = 0;
        const std::string fp = fingerprint(o);
        WeightAverage averages(o.weightAverageDecay);
        std::error_code noCheckpoint;  // a dangling or looping symlink still "exists": openArchive names its problem
        if (o.resume && std::filesystem::exists(std::filesystem::symlink_status(ckpt, noCheckpoint)))
            guardArchiveRead(ckpt, "corrupted checkpoint", [&] {
                torch::serialize::InputArchive a;
                openArchive(a, ckpt, "checkpoint");
                c10::IValue v;
                if (!a.try_read("fingerprint", v) || !v.isString())
                    throw InputError(ckpt, "fingerprint", "not an AVIN training checkpoint");
                if (v.toStringRef() != fp)
                    throw InputError(ckpt, "fingerprint",
                                     "was written with other options (" + v.toStringRef() + "); now: " + fp +
                                         ". Use the same options or another --checkpoint");
                checkCheckpointData(a, ckpt, trainSet);
                copyParameters(*readNetwork(a, ckpt, &o.network)->net, *impl->net, ckpt);
                torch::serialize::InputArchive oa;
                a.read("optimizer", oa);
                optimizer->load(oa);
                auto readD = [&](const char *k) {
                    c10::IValue x;
                    a.read(k, x);
                    return x.toDouble();
                };
                startEpoch = static_cast<int>(readD("epoch"));
                cpuBefore = readD("cpu_seconds");
                wallBefore = readD("wall_seconds");
                sum.bestSuccess = readD("best_success");
                sum.bestAccuracy = readD("best_accuracy");
                sum.bestEpoch = static_cast<int>(readD("best_epoch"));
                // Checkpoints written before the history was kept have none: it starts here.
                c10::IValue h;
                if (a.try_read("history", h) && h.isString())
                    history = h.toStringRef();
                if (o.weightAverageDecay > 0)
                {
                    torch::serialize::InputArchive avg;
                    if (!a.try_read("weight_average", avg))
                        throw InputError(ckpt, "weight_average", "missing (the fingerprint says the run averages weights)");
                    averages.load(avg, *impl->net, ckpt);
                }
                std::fprintf(stderr, "resuming %s at epoch %d (%.0f s CPU so far)\n", ckpt.c_str(), startEpoch, cpuBefore);
            });
        else if (!o.initWeights.empty())
            initialiseFrom(o.initWeights, *impl);
        if (!averages.active())  // not resumed: the average starts from the initial weights (no-op when off)
            averages.start(*impl->net);

        const double cpuStart = processCpuSeconds();
        const auto wallStart = std::chrono::steady_clock::now();
        auto cpuNow = [&]() { return cpuBefore + processCpuSeconds() - cpuStart; };
        auto wallNow = [&]() {
            return wallBefore + std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
        };
        auto lastCheckpoint = std::chrono::steady_clock::now();

        auto saveCheckpoint = [&](int epochsDone) {
            torch::serialize::OutputArchive a;
            a.write("fingerprint", c10::IValue(fp));
            a.write("train_data", c10::IValue(trainSet.identity()));
            writeNetwork(a, *impl);
            torch::serialize::OutputArchive oa;
            optimizer->save(oa);
            a.write("optimizer", oa);
            a.write("epoch", c10::IValue(static_cast<double>(epochsDone)));
            a.write("cpu_seconds", c10::IValue(cpuNow()));
            a.write("wall_seconds", c10::IValue(wallNow()));
            a.write("best_success", c10::IValue(sum.bestSuccess));
            a.write("best_accuracy", c10::IValue(sum.bestAccuracy));
            a.write("best_epoch", c10::IValue(static_cast<double>(sum.bestEpoch)));
            a.write("history", c10::IValue(history));
            if (averages.active())
            {
                torch::serialize::OutputArchive avg;
                averages.save(avg);
                a.write("weight_average", avg);
            }
            std::ostringstream bytes;
            a.save_to(bytes);
            writeFileAtomic(ckpt, bytes.str());
            lastCheckpoint = std::chrono::steady_clock::now();
        };

        const bool tty = isatty(STDERR_FILENO) != 0;
        const int S = o.network.mapSize;
        data::WindowBatch batch;
        std::vector<std::int64_t> labels;
        double samplesPerSec = 0;
        int epoch = startEpoch;
        double lastLoss = 0, lastAcc = 0;

        auto writeCard = [&](const EvalMetrics *m) {
            nlohmann::json card;
            card["format"] = "avin-model-card-1";
            card["model_file"] = std::filesystem::path(o.output).filename().string();
            for (const auto &[k, v] : o.network.describe())
                card["architecture"][k] = v;
            card["parameters"] = impl->net->parameterCount();
            card["map_size"] = S;
            card["dataset"]["train"] = o.trainSet;
            card["dataset"]["validation"] = o.validationSet;
            card["dataset"]["kind"] = data::kindName(trainSet.kind);
            card["dataset"]["corner_cutting"] = trainSet.cornerCutting;
            card["dataset"]["seed"] = trainSet.seed;
            card["dataset"]["train_tasks"] = tasks.size();
            card["dataset"]["description"] = o.dataDescription;
            card["training"]["seed"] = o.seed;
            if (!o.initWeights.empty())
                card["training"]["initial_weights"] = o.initWeights;
            if (o.weightAverageDecay > 0)
                card["training"]["weight_average_decay"] = o.weightAverageDecay;
            if (invalidLoss)
                card["training"]["invalid_action_loss"] = o.invalidActionLossWeight;
            card["training"]["optimizer"] = "RMSprop(lr, alpha 0.99, eps 1e-6)";
            card["training"]["batch"] = o.batchSize;
            card["training"]["learning_rate"] = o.learningRate;
            card["training"]["schedule"] = o.schedule;
            if (o.schedule == "cyclic")
                card["training"]["cycle"] = {{"first_epochs", o.cycleEpochs},
                                             {"growth", o.cycleGrowth},
                                             {"decay", o.cycleDecay},
                                             {"floor", o.minLearningRate},
                                             {"optimizer_reset", o.resetOptimizerOnRestart}};
            card["training"]["epochs_done"] = epoch;
            card["training"]["epoch_limit"] = o.epochs;
            card["training"]["cpu_budget_s"] = o.cpuBudgetSeconds;
            card["training"]["cpu_seconds"] = cpuNow();
            card["training"]["wall_seconds"] = wallNow();
            card["training"]["threads"] = o.threads;
            card["training"]["device"] = o.device;
            card["training"]["samples_per_second"] = samplesPerSec;
            card["training"]["history_file"] = std::filesystem::path(historyFile).filename().string();
            char host[256] = {0};
            gethostname(host, sizeof host - 1);
            card["training"]["machine"] = std::string(host) + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
            card["validation"]["best_epoch"] = sum.bestEpoch;
            card["validation"]["best_success"] = sum.bestSuccess;
            card["validation"]["best_accuracy"] = sum.bestAccuracy;
            card["validation"]["environments"] = o.validationEnvironments;
            if (m)
                card["validation"]["last"] = {{"success", m->success}, {"accuracy", m->accuracy},
                                              {"path_difference", m->pathDifference}};
            writeFileAtomic(o.output + ".json", card.dump(2) + "\n");
        };

        // Validation and the model file see the averaged weights when averaging (swapped in and out).
        auto validate = [&]() -> EvalMetrics {
            impl->net->eval();
            EvalOptions eo;
            eo.timedTasks = 0;
            eo.maxEnvironments = o.validationEnvironments;
            eo.threads = o.threads;
            averages.swap(*impl->net);
            const auto m = evaluate(model, valSet, eo);
            averages.swap(*impl->net);
            impl->net->train();
            return m;
        };
        auto saveModel = [&]() {
            impl->net->eval();
            averages.swap(*impl->net);
            model.save(o.output);
            averages.swap(*impl->net);
            impl->net->train();
        };

        while (epoch < o.epochs)
        {
            if (o.cpuBudgetSeconds > 0 && cpuNow() >= o.cpuBudgetSeconds)
            {
                sum.stoppedByBudget = true;
                break;
            }
            bool restart = false;
            const double lr = scheduledLearningRate(o, epoch, &restart);
            if (restart && o.resetOptimizerOnRestart)
                optimizer = makeOptimizer();
            for (auto &g : optimizer->param_groups())
                static_cast<torch::optim::RMSpropOptions &>(g.options()).lr(lr);

            // One sub-path per training task, in a shuffled order; all randomness of the epoch comes
            // from (seed, epoch), so a resumed run draws exactly what an uninterrupted one would.
            grid::Rng rng(grid::Rng::deriveSeed(o.seed, 1000003ULL + static_cast<std::uint64_t>(epoch)));
            std::vector<std::size_t> order(tasks.size());
            for (std::size_t i = 0; i < order.size(); ++i)
                order[i] = i;
            for (std::size_t i = order.size(); i > 1; --i)
                std::swap(order[i - 1], order[static_cast<std::size_t>(rng.uniformInt(0, static_cast<std::int64_t>(i)))]);
            const auto t0 = std::chrono::steady_clock::now();
            double lossSum = 0, correct = 0;
            std::size_t seen = 0;
            for (std::size_t begin = 0; begin < order.size(); begin += static_cast<std::size_t>(o.batchSize))
            {
                const std::size_t end = std::min(order.size(), begin + static_cast<std::size_t>(o.batchSize));
                const int B = static_cast<int>(end - begin);
                if (batch.batch != B || batch.size != S)
                    batch.resize(S, B);
                labels.resize(static_cast<std::size_t>(B));
                for (int b = 0; b < B; ++b)
                {
                    const TaskRef &ref = tasks[order[begin + static_cast<std::size_t>(b)]];
                    const auto &env = trainSet.environments[static_cast<std::size_t>(ref.env)];
                    const auto &path = env.tasks[static_cast<std::size_t>(ref.task)].path;
                    // Sub-path [t1, t2] of length L in 1..H-1 (H = poses), as the authors sample it.
                    const auto H = static_cast<std::int64_t>(path.size());
                    const auto L = rng.uniformInt(1, H);
                    const auto t1 = rng.uniformInt(0, H - L);
                    const auto t2 = t1 + L;
                    const auto &p = path[static_cast<std::size_t>(t1)], &q = path[static_cast<std::size_t>(t1 + 1)];
                    data::fillWindow(env.map, p, path[static_cast<std::size_t>(t2)], se2, batch, b);
                    labels[static_cast<std::size_t>(b)] =
                        se2 ? data::pathActions({p, q}, trainSet.kind, trainSet.numHeadings)[0]
                            : search::moveIndex2D(q.x - p.x, q.y - p.y);
                    if (invalidLoss)
                    {
                        data::allowValidActions(env.map, p, moveRule, batch, b);
                        // The expert's step counts as valid whatever the check says (it always is on
                        // generated data), so no row is empty and the term stays finite.
                        batch.allowed[static_cast<std::size_t>(b) * numActions + labels[static_cast<std::size_t>(b)]] = 1;
                    }
                }
                auto occ = occupancyTensor(batch, device), goal = goalTensor(batch, device);
                auto y = torch::from_blob(labels.data(), {B}, torch::kInt64).to(device);
                optimizer->zero_grad();
                auto logits = impl->net->forward(occ, goal, headingTensor(o.network, batch, device));
                auto loss = torch::nn::functional::cross_entropy(
                    logits, y, torch::nn::functional::CrossEntropyFuncOptions().weight(classWeights));
                if (invalidLoss)
                {
                    // -log P(valid) = logsumexp(all logits) - logsumexp(valid logits).
                    auto valid = torch::from_blob(batch.allowed.data(), {B, numActions}, torch::kUInt8)
                                     .to(device)
                                     .to(torch::kBool);
                    auto validOnly = logits.masked_fill(valid.logical_not(), -std::numeric_limits<float>::infinity());
                    loss = loss + o.invalidActionLossWeight * (logits.logsumexp(1) - validOnly.logsumexp(1)).mean();
                }
                loss.backward();
                optimizer->step();
                averages.update(*impl->net);
                lossSum += loss.item<double>() * B;
                correct += (logits.argmax(1) == y).sum().item<double>();
                seen += static_cast<std::size_t>(B);
                if (tty && o.progress)
                {
                    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    std::fprintf(stderr, "\r  epoch %d/%d  %5.1f%%  loss %.4f  acc %5.1f%%  %.0f samples/s   ", epoch + 1,
                                 o.epochs, 100.0 * seen / order.size(), lossSum / seen, 100.0 * correct / seen, seen / el);
                }
            }
            const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            samplesPerSec = seen / std::max(el, 1e-9);
            lastLoss = lossSum / seen;
            lastAcc = correct / seen;
            ++epoch;

            std::string val;
            const bool validateNow = !o.validationSet.empty() &&
                                     (epoch % std::max(1, o.validateEvery) == 0 || epoch == o.epochs);
            EvalMetrics m;
            if (validateNow)
            {
                m = validate();
                char b[160];
                std::snprintf(b, sizeof b, "  val success %.1f%% acc %.1f%%", 100 * m.success, 100 * m.accuracy);
                val = b;
                if (m.success > sum.bestSuccess || (m.success == sum.bestSuccess && m.accuracy > sum.bestAccuracy))
                {
                    sum.bestSuccess = m.success;
                    sum.bestAccuracy = m.accuracy;
                    sum.bestEpoch = epoch;
                    saveModel();
                    writeCard(&m);
                    val += " (best)";
                }
            }
            else if (o.validationSet.empty())
            {
                saveModel();
                writeCard(nullptr);
            }
            history += historyRow(epoch, cpuNow(), wallNow(), lr, lastLoss, lastAcc, validateNow ? &m : nullptr) + "\n";
            writeFileAtomic(historyFile, HISTORY_HEADER + history);  // small; kept current every epoch
            // Time left: the smaller of the epoch limit and the CPU budget.
            const double perEpochCpu = (cpuNow() - cpuBefore) / std::max(1, epoch - startEpoch);
            double left = perEpochCpu * (o.epochs - epoch) / std::max(1, o.threads);
            if (o.cpuBudgetSeconds > 0)
                left = std::min(left, std::max(0.0, o.cpuBudgetSeconds - cpuNow()) / std::max(1, o.threads));
            if (o.progress)
                std::fprintf(stderr, "%sepoch %d/%d  lr %.2e  loss %.4f  acc %.1f%%  %.0f samples/s%s  left ~%s\n",
                             tty ? "\r" : "", epoch, o.epochs, lr, lastLoss, 100 * lastAcc, samplesPerSec, val.c_str(),
                             fmtDuration(left).c_str());
            if (std::chrono::duration<double>(std::chrono::steady_clock::now() - lastCheckpoint).count() >=
                o.checkpointMinutes * 60.0)
                saveCheckpoint(epoch);
        }
        if (!o.validationSet.empty() && sum.bestEpoch < 0)
        {
            // Budget ended before any validation: validate what we have.
            const auto m = validate();
            sum.bestSuccess = m.success;
            sum.bestAccuracy = m.accuracy;
            sum.bestEpoch = epoch;
            // The last row of the history gets this validation's figures.
            const auto lastRow = history.rfind(",,,\n");
            if (lastRow != std::string::npos && lastRow + 4 == history.size())
                history.replace(lastRow, 4, validationFields(&m) + "\n");
            saveModel();
            writeCard(&m);
        }
        // After the fallback validation: a resume knows that model as the best so far.
        saveCheckpoint(epoch);
        writeFileAtomic(historyFile, HISTORY_HEADER + history);
        sum.epochsDone = epoch;
        sum.cpuSeconds = cpuNow();
        sum.wallSeconds = wallNow();
        sum.samplesPerSecond = samplesPerSec;
        // Keep the card's training totals current even when the best model came earlier.
        if (std::filesystem::exists(o.output + ".json"))
        {
            nlohmann::json card = nlohmann::json::parse(readModelCardText(o.output + ".json"), nullptr, false);
            if (!card.is_discarded())
            {
                card["training"]["epochs_done"] = epoch;
                card["training"]["cpu_seconds"] = sum.cpuSeconds;
                card["training"]["wall_seconds"] = sum.wallSeconds;
                // The budget and its note may change across resumes (a common budget for several
                // networks): the card states the latest.
                card["training"]["cpu_budget_s"] = o.cpuBudgetSeconds;
                card["dataset"]["description"] = o.dataDescription;
                writeFileAtomic(o.output + ".json", card.dump(2) + "\n");
            }
        }
        return sum;
    }
}  // namespace avin::learning
