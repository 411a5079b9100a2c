// Google Benchmark program for the learning layer: VIN, HVIN and AVIN-2D with the paper's default
// configs (NetworkConfig::defaults) at 32 x 32 (and 64 x 64 on request).
//
//   bench_learning [--avin_sizes=32,64] [--avin_envs=10] [--avin_train_steps=12] [--avin_calls=200]
//                  [--avin_paths=70] [--avin_model=models/avin2d_grid2d_32.pt] [--avin_no_rss]
//                  [--avin_profile] [--benchmark_filter=...]
//   bench_learning --avin_rss=AVIN2D [--avin_sizes=32] [--avin_rss_model=PATH]   (child mode)
//   bench_learning --avin_golden=DIR [--avin_sizes=32]   (models + logits for pytorch_reference.py --golden)
//
// What is measured (wall-clock; each benchmark also keeps its own per-step samples, and the summary
// table at the end shows their medians):
//  train/ARCH/S      the real training step on a batch of 128 robot-centred windows (sub-paths drawn
//                    as the trainer draws them): zero_grad, forward, cross-entropy weighted by inverse
//                    action frequencies, backward, RMSprop step (lr 1e-3, alpha 0.99, eps 1e-6, as
//                    the trainer), loss.item(); 2 intra-op threads. The windows are filled before the
//                    timed loop (the trainer fills them in the same thread; that costs ~1 % here).
//  forward1/ARCH/S   one network call at batch 1 through Model::act (what a rollout calls), 1 thread.
//  rollout/ARCH/S/M  full-path batch-1 rollouts, one task at a time (data::rollout, maxBatch 1,
//                    windows rebuilt after every step), 1 thread, M = untrained | shipped (the model
//                    file, when it exists and matches ARCH/S). Path lengths differ between models, so
//                    steps per path and ms per step are reported too.
//  rss               peak RSS (VmHWM) of a separate process (this program with --avin_rss=ARCH) that
//                    only loads Torch, builds / loads the model and runs the batch-1 rollouts: a
//                    training run in the same process would inflate it.
//  --avin_profile    an op-level view (at::RecordFunction callbacks, top-level ops only): per batch-1
//                    forward and per training step, time and calls per op.
//
// The tasks come from avin::data::generateDataset (2D random rectangles, fixed seed 20190, not the
// training set's seed).
#include <ATen/record_function.h>
#include <benchmark/benchmark.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/grid/random.h"
#include "avin/learning/evaluator.h"
#include "avin/learning/model.h"
#include "avin/search/grid2d.h"
#include "avin_se2.h"
#include "model_impl.h"
#include "networks.h"

namespace
{
    using avin::learning::Model;
    using avin::learning::NetworkConfig;
    using Arch = NetworkConfig::Arch;
    using Clock = std::chrono::steady_clock;

    // ------------------------------------------------------------------------------ options --
    std::vector<int> g_sizes{32};
    int g_envs = 10;         // environments of the generated task set (x 7 tasks)
    int g_trainSteps = 12;   // timed training steps per network (after 3 warm-up steps)
    int g_calls = 200;       // timed batch-1 calls per network (after 20 warm-up calls)
    int g_paths = 70;        // timed rollouts per network and model (at most the task count)
    int g_batch = 128;
    int g_trainThreads = 2;
    bool g_rss = true;
    bool g_profile = false;
    std::string g_model = AVIN_SOURCE_DIR "/models/avin2d_grid2d_32.pt";
    constexpr std::uint64_t DATA_SEED = 20190;
    constexpr std::uint64_t MODEL_SEED = 1;
    const Arch ARCHS[] = {Arch::VIN, Arch::HVIN, Arch::AVIN2D};

    double msSince(Clock::time_point t0)
    {
        return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    }

    double median(std::vector<double> v)
    {
        if (v.empty())
            return 0.0;
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }

    double mean(const std::vector<double> &v)
    {
        return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    }

    // ---------------------------------------------------------------------------- datasets --
    const avin::data::Dataset &dataset(int size)
    {
        static std::map<int, avin::data::Dataset> cache;
        auto it = cache.find(size);
        if (it != cache.end())
            return it->second;
        avin::data::GenerateOptions o;
        o.kind = avin::data::DatasetKind::Grid2D;
        o.size = size;
        o.numEnvironments = g_envs;
        o.tasksPerEnvironment = 7;
        o.seed = DATA_SEED;
        o.threads = 1;
        return cache.emplace(size, avin::data::generateDataset(o)).first->second;
    }

    /// Training batches drawn as the trainer draws them: one random sub-path per task, the window at
    /// the sub-path's first pose, its goal at the sub-path's end, the label the expert's next move.
    struct TrainBatch
    {
        avin::data::WindowBatch windows;
        std::vector<std::int64_t> labels;
    };

    std::vector<TrainBatch> trainingBatches(const avin::data::Dataset &ds, int count, int batch)
    {
        std::vector<const avin::data::Task *> tasks;
        std::vector<const avin::data::Environment *> envs;
        for (const auto &env : ds.environments)
            for (const auto &t : env.tasks)
                if (t.path.size() >= 2)
                {
                    tasks.push_back(&t);
                    envs.push_back(&env);
                }
        avin::grid::Rng rng(DATA_SEED + 17);
        std::vector<TrainBatch> out(static_cast<std::size_t>(count));
        for (auto &b : out)
        {
            b.windows.resize(ds.size, batch);
            b.labels.resize(static_cast<std::size_t>(batch));
            for (int i = 0; i < batch; ++i)
            {
                const auto k = static_cast<std::size_t>(rng.uniformInt(0, static_cast<std::int64_t>(tasks.size())));
                const auto &path = tasks[k]->path;
                const auto H = static_cast<std::int64_t>(path.size());
                const auto L = rng.uniformInt(1, H);
                const auto t1 = rng.uniformInt(0, H - L);
                const auto &p = path[static_cast<std::size_t>(t1)], &q = path[static_cast<std::size_t>(t1 + 1)];
                avin::data::fillWindow(envs[k]->map, p, path[static_cast<std::size_t>(t1 + L)], false, b.windows, i);
                b.labels[static_cast<std::size_t>(i)] = avin::search::moveIndex2D(q.x - p.x, q.y - p.y);
            }
        }
        return out;
    }

    /// Inverse action frequencies over all expert steps (the trainer's class weights).
    torch::Tensor classWeights(const avin::data::Dataset &ds)
    {
        std::vector<double> counts(8, 0.0);
        double total = 0;
        for (const auto &env : ds.environments)
            for (const auto &t : env.tasks)
                if (t.path.size() >= 2)
                    for (int a : avin::data::pathActions(t.path, ds.kind, 1))
                    {
                        counts[static_cast<std::size_t>(a)] += 1;
                        total += 1;
                    }
        std::vector<float> w(8);
        for (std::size_t a = 0; a < 8; ++a)
            w[a] = counts[a] > 0 ? static_cast<float>(total / (8.0 * counts[a])) : 1.0f;
        return torch::tensor(w);
    }

    NetworkConfig config(Arch arch, int size)
    {
        return NetworkConfig::defaults(arch, size);
    }

    std::string key(Arch arch, int size)
    {
        return avin::learning::archName(arch) + "/" + std::to_string(size);
    }

    /// The model file as a Model, when it exists and holds @p arch at @p size.
    bool shippedModel(Arch arch, int size, std::unique_ptr<Model> &out)
    {
        if (g_model.empty() || !std::filesystem::exists(g_model))
            return false;
        try
        {
            const auto expected = config(arch, size);
            out = std::make_unique<Model>(Model::load(g_model, &expected));
            return true;
        }
        catch (const std::exception &)
        {
            return false;  // another architecture or size
        }
    }

    // ----------------------------------------------------------------------------- results --
    struct Row
    {
        std::int64_t parameters{0};
        double trainStepMs{0};      // median
        double trainSamplesPerS{0};  // batch / median step
        double forwardMs{0};        // median batch-1 call
        double forwardMeanMs{0};
        struct Rollout
        {
            bool done{false};
            double medianMs{0}, meanMs{0}, stepsPerPath{0}, msPerStep{0}, success{0};
            int paths{0};
        } untrained, shipped;
        double rssMiB{0}, rssBaselineMiB{0}, rssShippedMiB{0};
    };
    std::map<std::string, Row> g_rows;  // key(arch, size)

    // -------------------------------------------------------------------------- benchmarks --
    void trainStep(benchmark::State &state, Arch arch, int size)
    {
        torch::set_num_threads(g_trainThreads);
        const auto &ds = dataset(size);
        auto batches = trainingBatches(ds, 4, g_batch);
        const auto weights = classWeights(ds);
        Model model = Model::create(config(arch, size), MODEL_SEED);
        auto impl = model.impl();
        impl->net->train();
        torch::optim::RMSprop optimizer(impl->net->parameters(), torch::optim::RMSpropOptions(1e-3).eps(1e-6).alpha(0.99));
        std::size_t next = 0;
        auto step = [&]() {
            auto &b = batches[next++ % batches.size()];
            auto occ = avin::learning::occupancyTensor(b.windows, impl->device);
            auto goal = avin::learning::goalTensor(b.windows, impl->device);
            auto y = torch::from_blob(b.labels.data(), {g_batch}, torch::kInt64);
            optimizer.zero_grad();
            auto logits = impl->net->forward(occ, goal);
            auto loss = torch::nn::functional::cross_entropy(
                logits, y, torch::nn::functional::CrossEntropyFuncOptions().weight(weights));
            loss.backward();
            optimizer.step();
            return loss.item<double>();
        };
        for (int i = 0; i < 3; ++i)
            step();
        std::vector<double> ms;
        for (auto _ : state)
        {
            const auto t0 = Clock::now();
            benchmark::DoNotOptimize(step());
            ms.push_back(msSince(t0));
        }
        state.counters["samples/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * g_batch,
                                                         benchmark::Counter::kIsRate);
        state.counters["params"] = static_cast<double>(model.parameterCount());
        auto &row = g_rows[key(arch, size)];
        row.parameters = model.parameterCount();
        row.trainStepMs = median(ms);
        row.trainSamplesPerS = g_batch / (row.trainStepMs / 1000.0);
        state.counters["median_ms"] = row.trainStepMs;
    }

    avin::data::WindowBatch startWindow(const avin::data::Dataset &ds)
    {
        avin::data::WindowBatch w;
        w.resize(ds.size, 1);
        const auto &env = ds.environments.front();
        avin::data::fillWindow(env.map, env.start, env.tasks.front().goal, false, w, 0);
        return w;
    }

    void forward1(benchmark::State &state, Arch arch, int size)
    {
        Model::setThreads(1);
        const auto &ds = dataset(size);
        Model model = Model::create(config(arch, size), MODEL_SEED);
        auto w = startWindow(ds);
        std::vector<int> actions;
        for (int i = 0; i < 20; ++i)
            model.act(w, actions);
        std::vector<double> ms;
        for (auto _ : state)
        {
            const auto t0 = Clock::now();
            model.act(w, actions);
            benchmark::DoNotOptimize(actions.data());
            ms.push_back(msSince(t0));
        }
        auto &row = g_rows[key(arch, size)];
        row.parameters = model.parameterCount();
        row.forwardMs = median(ms);
        row.forwardMeanMs = mean(ms);
        state.counters["median_ms"] = row.forwardMs;
    }

    Row::Rollout timeRollouts(const Model &model, const avin::data::Dataset &ds, int maxPaths)
    {
        const auto tasks = avin::learning::rolloutTasks(ds);
        avin::data::RolloutOptions ro;
        ro.windowSize = ds.size;
        ro.maxBatch = 1;
        const auto policy = model.policy();
        // Warm-up: one rollout (first-call allocations, lazy init).
        avin::data::rollout({tasks.front()}, policy, ro);
        Row::Rollout r;
        std::vector<double> ms;
        double steps = 0, ok = 0;
        const std::size_t n = std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(std::max(1, maxPaths)));
        for (std::size_t i = 0; i < n; ++i)
        {
            const auto t0 = Clock::now();
            const auto result = avin::data::rollout({tasks[i]}, policy, ro);
            ms.push_back(msSince(t0));
            steps += result.front().steps;
            ok += result.front().success() ? 1 : 0;
        }
        r.done = true;
        r.paths = static_cast<int>(n);
        r.medianMs = median(ms);
        r.meanMs = mean(ms);
        r.stepsPerPath = steps / static_cast<double>(n);
        r.msPerStep = std::accumulate(ms.begin(), ms.end(), 0.0) / std::max(1.0, steps);
        r.success = ok / static_cast<double>(n);
        return r;
    }

    void rolloutBench(benchmark::State &state, Arch arch, int size, bool shipped)
    {
        Model::setThreads(1);
        const auto &ds = dataset(size);
        std::unique_ptr<Model> model;
        if (shipped)
        {
            if (!shippedModel(arch, size, model))
            {
                state.SkipWithError("no shipped model for this architecture and size");
                for (auto _ : state)
                {
                }
                return;
            }
        }
        else
            model = std::make_unique<Model>(Model::create(config(arch, size), MODEL_SEED));
        Row::Rollout r;
        for (auto _ : state)
            r = timeRollouts(*model, ds, g_paths);
        state.counters["median_ms_path"] = r.medianMs;
        state.counters["mean_ms_path"] = r.meanMs;
        state.counters["steps_path"] = r.stepsPerPath;
        state.counters["ms_step"] = r.msPerStep;
        state.counters["success"] = r.success;
        auto &row = g_rows[key(arch, size)];
        (shipped ? row.shipped : row.untrained) = r;
    }

    // -------------------------------------------------------------------------- RSS child --
    double vmHWM()
    {
        return avin::learning::peakRssMiB();
    }

    double currentRssMiB()
    {
        std::FILE *f = std::fopen("/proc/self/status", "r");
        if (!f)
            return 0;
        char line[256];
        double v = 0;
        while (std::fgets(line, sizeof line, f))
            if (std::strncmp(line, "VmRSS:", 6) == 0)
                v = std::atof(line + 6) / 1024.0;
        std::fclose(f);
        return v;
    }

    /// Child mode: Torch loaded, one model, batch-1 rollouts only; prints one line.
    int rssChild(const std::string &archName, const std::string &modelPath)
    {
        const double baseline = vmHWM();
        Model::setThreads(1);
        const Arch arch = avin::learning::parseArch(archName);
        const int size = g_sizes.front();
        const auto &ds = dataset(size);
        std::unique_ptr<Model> model;
        if (!modelPath.empty())
        {
            const auto expected = config(arch, size);
            model = std::make_unique<Model>(Model::load(modelPath, &expected));
        }
        else
            model = std::make_unique<Model>(Model::create(config(arch, size), MODEL_SEED));
        const double afterModel = currentRssMiB();
        const auto r = timeRollouts(*model, ds, g_paths);
        std::printf("RSS arch=%s size=%d model=%s baseline_mib=%.1f after_model_mib=%.1f peak_mib=%.1f paths=%d\n",
                    archName.c_str(), size, modelPath.empty() ? "untrained" : "shipped", baseline, afterModel, vmHWM(),
                    r.paths);
        return 0;
    }

    /// Runs this program in child mode and parses its line; false when it failed.
    bool measureRss(Arch arch, int size, bool shipped, double &peak, double &baseline)
    {
        char self[4096];
        const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        if (n <= 0)
            return false;
        self[n] = 0;
        std::string cmd = std::string("'") + self + "' --avin_rss=" + avin::learning::archName(arch) +
                          " --avin_sizes=" + std::to_string(size) + " --avin_envs=" + std::to_string(g_envs) +
                          " --avin_paths=" + std::to_string(g_paths);
        if (shipped)
            cmd += " --avin_rss_model='" + g_model + "'";
        std::FILE *p = popen(cmd.c_str(), "r");
        if (!p)
            return false;
        char line[512];
        bool found = false;
        while (std::fgets(line, sizeof line, p))
        {
            std::fputs(line, stderr);
            const char *b = std::strstr(line, "baseline_mib=");
            const char *k = std::strstr(line, "peak_mib=");
            if (b && k)
            {
                baseline = std::atof(b + 13);
                peak = std::atof(k + 9);
                found = true;
            }
        }
        return pclose(p) == 0 && found;
    }

    // ---------------------------------------------------------------------------- profile --
    /// Top-level op times via RecordFunction callbacks (FUNCTION and BACKWARD_FUNCTION scopes).
    struct OpStats
    {
        double us{0};
        long calls{0};
    };
    std::map<std::string, OpStats> g_ops;
    thread_local int t_depth = 0;

    struct TimedContext : public at::ObserverContext
    {
        Clock::time_point start;
        bool top{false};
    };

    std::unique_ptr<at::ObserverContext> onStart(const at::RecordFunction &)
    {
        auto ctx = std::make_unique<TimedContext>();
        ctx->top = t_depth++ == 0;
        ctx->start = Clock::now();
        return ctx;
    }

    void onEnd(const at::RecordFunction &fn, at::ObserverContext *base)
    {
        --t_depth;
        auto *ctx = static_cast<TimedContext *>(base);
        if (!ctx || !ctx->top)
            return;
        auto &s = g_ops[fn.name()];
        s.us += std::chrono::duration<double, std::micro>(Clock::now() - ctx->start).count();
        s.calls += 1;
    }

    void printOps(const char *title, double wallMsPerCall, int calls)
    {
        std::vector<std::pair<std::string, OpStats>> v(g_ops.begin(), g_ops.end());
        std::sort(v.begin(), v.end(), [](const auto &a, const auto &b) { return a.second.us > b.second.us; });
        double total = 0;
        long count = 0;
        for (const auto &e : v)
        {
            total += e.second.us;
            count += e.second.calls;
        }
        std::printf("\n%s: %.3f ms per call with the callbacks on (%.1f top-level ops per call, %.1f us "
                    "of them per call)\n",
                    title, wallMsPerCall, static_cast<double>(count) / calls, total / calls);
        std::printf("  %-44s %10s %10s %8s\n", "op (top level)", "calls/call", "us/call", "share");
        for (std::size_t i = 0; i < v.size() && i < 16; ++i)
            std::printf("  %-44s %10.1f %10.1f %7.1f%%\n", v[i].first.substr(0, 44).c_str(),
                        static_cast<double>(v[i].second.calls) / calls, v[i].second.us / calls,
                        100.0 * v[i].second.us / std::max(total, 1e-9));
    }

    void profile(Arch arch, int size)
    {
        const auto &ds = dataset(size);
        auto handle = at::addGlobalCallback(at::RecordFunctionCallback(onStart, onEnd)
                                                .scopes({at::RecordScope::FUNCTION, at::RecordScope::BACKWARD_FUNCTION}));
        {
            Model::setThreads(1);
            Model model = Model::create(config(arch, size), MODEL_SEED);
            auto w = startWindow(ds);
            std::vector<int> actions;
            for (int i = 0; i < 20; ++i)
                model.act(w, actions);
            g_ops.clear();
            const int calls = 100;
            const auto t0 = Clock::now();
            for (int i = 0; i < calls; ++i)
                model.act(w, actions);
            printOps((key(arch, size) + " batch-1 Model::act, 1 thread").c_str(), msSince(t0) / calls, calls);
        }
        {
            torch::set_num_threads(g_trainThreads);
            auto batches = trainingBatches(ds, 1, g_batch);
            const auto weights = classWeights(ds);
            Model model = Model::create(config(arch, size), MODEL_SEED);
            auto impl = model.impl();
            impl->net->train();
            torch::optim::RMSprop optimizer(impl->net->parameters(),
                                            torch::optim::RMSpropOptions(1e-3).eps(1e-6).alpha(0.99));
            auto &b = batches.front();
            auto step = [&]() {
                auto occ = avin::learning::occupancyTensor(b.windows, impl->device);
                auto goal = avin::learning::goalTensor(b.windows, impl->device);
                auto y = torch::from_blob(b.labels.data(), {g_batch}, torch::kInt64);
                optimizer.zero_grad();
                auto logits = impl->net->forward(occ, goal);
                auto loss = torch::nn::functional::cross_entropy(
                    logits, y, torch::nn::functional::CrossEntropyFuncOptions().weight(weights));
                loss.backward();
                optimizer.step();
                return loss.item<double>();
            };
            step();
            step();
            g_ops.clear();
            const int calls = 3;
            const auto t0 = Clock::now();
            for (int i = 0; i < calls; ++i)
                step();
            printOps((key(arch, size) + " training step, batch " + std::to_string(g_batch) + ", " +
                      std::to_string(g_trainThreads) + " threads")
                         .c_str(),
                     msSince(t0) / calls, calls);
        }
        at::removeCallback(handle);
    }

    // ----------------------------------------------------------------------------- golden --
    /// The cross-checks' model: seed MODEL_SEED, with the zero-initialised value-transition
    /// kernels randomised so that the value path matters; saved to @p path.
    Model goldenModel(const NetworkConfig &config, const std::string &path)
    {
        Model model = Model::create(config, MODEL_SEED);
        {
            torch::NoGradGuard ng;
            torch::manual_seed(7);
            for (auto &p : model.impl()->net->named_parameters())
                if (p.key().find("transition") != std::string::npos)
                    p.value().copy_(0.3 * torch::randn(p.value().sizes()));
        }
        model.save(path);
        return model;
    }

    /// The golden files for AVIN-SE2 at 32 x 32 (pytorch_reference_se2.py --golden): DIR/AVINSE2_32.pt and
    /// DIR/AVINSE2_32.bin = int32 B, S, L; B*S*S occupancy, B*S*S goal (orientation index 1..16 at
    /// the goal) floats; B int32 start headings; B*10 logits; per level int32 rows, side and the
    /// footprint kernel's rows*side*side floats (the kernels are not in the model file: they are
    /// rebuilt from the footprint). Windows from a small generated SE(2) dataset, the start heading
    /// of window b set to (3 b) mod 16 so that several headings are covered.
    void writeGoldenSe2(const std::string &dir)
    {
        constexpr int size = 32;
        const std::string base = dir + "/AVINSE2_" + std::to_string(size);
        const Model model = goldenModel(NetworkConfig::defaults(Arch::AVINSE2, size), base + ".pt");
        avin::data::GenerateOptions g;
        g.kind = avin::data::DatasetKind::SE2;
        g.size = size;
        g.numEnvironments = 2;
        g.threads = 1;
        g.seed = 3;
        const auto ds = avin::data::generateDataset(g);
        const auto tasks = avin::learning::rolloutTasks(ds);
        const int B = static_cast<int>(std::min<std::size_t>(tasks.size(), 8));
        avin::data::WindowBatch w;
        w.resize(size, B);
        for (int b = 0; b < B; ++b)
        {
            auto start = tasks[static_cast<std::size_t>(b)].start;
            start.h = (3 * b) % ds.numHeadings;
            avin::data::fillWindow(*tasks[static_cast<std::size_t>(b)].map, start, tasks[static_cast<std::size_t>(b)].goal,
                                   true, w, b);
        }
        std::vector<float> logits;
        model.logits(w, logits);
        const auto *net = dynamic_cast<const avin::learning::AvinSe2Impl *>(model.impl()->net.ptr().get());
        if (!net)
            throw std::runtime_error("AVINSE2 model without an AvinSe2Impl");
        const int L = model.config().levels;
        std::FILE *f = std::fopen((base + ".bin").c_str(), "wb");
        if (!f)
            throw std::runtime_error("cannot write " + base + ".bin");
        const std::int32_t header[3] = {B, size, L};
        std::fwrite(header, sizeof header, 1, f);
        std::fwrite(w.occupancy.data(), sizeof(float), w.occupancy.size(), f);
        std::fwrite(w.goal.data(), sizeof(float), w.goal.size(), f);
        std::vector<std::int32_t> headings(w.heading.begin(), w.heading.begin() + B);
        std::fwrite(headings.data(), sizeof(std::int32_t), headings.size(), f);
        std::fwrite(logits.data(), sizeof(float), logits.size(), f);
        for (int l = 1; l <= L; ++l)
        {
            const torch::Tensor k = net->footprintKernel(l).to(torch::kFloat32).contiguous();
            const std::int32_t dims[2] = {static_cast<std::int32_t>(k.size(0)), static_cast<std::int32_t>(k.size(2))};
            std::fwrite(dims, sizeof dims, 1, f);
            std::fwrite(k.data_ptr<float>(), sizeof(float), static_cast<std::size_t>(k.numel()), f);
        }
        std::fclose(f);
        std::printf("golden: %s.{pt,bin} (%d windows)\n", base.c_str(), B);
    }

    /// For the PyTorch reference's cross-check: per network, a model file (goldenModel) and
    /// DIR/ARCH_S.bin = int32 B, int32 S, B*S*S occupancy floats, B*S*S goal floats, B*8 logits
    /// (little-endian), the logits from Model::logits on the first B start windows of the tasks;
    /// then the AVIN-SE2 files (writeGoldenSe2).
    void writeGolden(const std::string &dir)
    {
        std::filesystem::create_directories(dir);
        for (int size : g_sizes)
            for (Arch arch : ARCHS)
            {
                const auto &ds = dataset(size);
                const std::string base = dir + "/" + avin::learning::archName(arch) + "_" + std::to_string(size);
                const Model model = goldenModel(config(arch, size), base + ".pt");
                const auto tasks = avin::learning::rolloutTasks(ds);
                const int B = static_cast<int>(std::min<std::size_t>(tasks.size(), 8));
                avin::data::WindowBatch w;
                w.resize(size, B);
                for (int b = 0; b < B; ++b)
                    avin::data::fillWindow(*tasks[static_cast<std::size_t>(b)].map, tasks[static_cast<std::size_t>(b)].start,
                                           tasks[static_cast<std::size_t>(b)].goal, false, w, b);
                std::vector<float> logits;
                model.logits(w, logits);
                std::FILE *f = std::fopen((base + ".bin").c_str(), "wb");
                if (!f)
                    throw std::runtime_error("cannot write " + base + ".bin");
                const std::int32_t header[2] = {B, size};
                std::fwrite(header, sizeof header, 1, f);
                std::fwrite(w.occupancy.data(), sizeof(float), w.occupancy.size(), f);
                std::fwrite(w.goal.data(), sizeof(float), w.goal.size(), f);
                std::fwrite(logits.data(), sizeof(float), logits.size(), f);
                std::fclose(f);
                std::printf("golden: %s.{pt,bin} (%d windows)\n", base.c_str(), B);
            }
        writeGoldenSe2(dir);
    }

    // ---------------------------------------------------------------------------- summary --
    void printSummary()
    {
        std::printf("\n== bench_learning summary (medians; batch %d training on %d threads, batch-1 on 1 thread) ==\n",
                    g_batch, g_trainThreads);
        std::printf("%-10s %5s %9s %11s %12s %10s | %-42s | %-50s | %9s %9s %9s\n", "network", "S", "params",
                    "train ms", "samples/s", "fwd1 ms", "rollout untrained ms/path median, mean (steps, ms/step)",
                    "rollout shipped ms/path median, mean (steps, ms/step, succ)", "RSS MiB", "RSS ship", "base MiB");
        for (int size : g_sizes)
            for (Arch arch : ARCHS)
            {
                auto it = g_rows.find(key(arch, size));
                if (it == g_rows.end())
                    continue;
                const Row &r = it->second;
                char u[96] = "-", s[96] = "-";
                if (r.untrained.done)
                    std::snprintf(u, sizeof u, "%.2f, %.2f (%.1f, %.3f)", r.untrained.medianMs, r.untrained.meanMs, r.untrained.stepsPerPath,
                                  r.untrained.msPerStep);
                if (r.shipped.done)
                    std::snprintf(s, sizeof s, "%.2f, %.2f (%.1f, %.3f, %.0f%%)", r.shipped.medianMs, r.shipped.meanMs, r.shipped.stepsPerPath,
                                  r.shipped.msPerStep, 100 * r.shipped.success);
                std::printf("%-10s %5d %9lld %11.1f %12.0f %10.3f | %-42s | %-50s | %9.1f %9.1f %9.1f\n",
                            avin::learning::archName(arch).c_str(), size, static_cast<long long>(r.parameters),
                            r.trainStepMs, r.trainSamplesPerS, r.forwardMs, u, s, r.rssMiB, r.rssShippedMiB,
                            r.rssBaselineMiB);
            }
        std::printf("(0 / '-' = not measured in this run; RSS = VmHWM of a separate inference-only process, "
                    "'base' = its VmHWM right after start, Torch loaded)\n");
        std::fflush(stdout);
    }

    std::vector<int> parseSizes(const std::string &text)
    {
        std::vector<int> sizes;
        std::stringstream in(text);
        std::string item;
        while (std::getline(in, item, ','))
            if (!item.empty())
                sizes.push_back(std::atoi(item.c_str()));
        return sizes;
    }
}  // namespace

int main(int argc, char **argv)
{
    std::string rssArch, rssModel, golden;
    std::vector<char *> rest{argv[0]};
    for (int i = 1; i < argc; ++i)
    {
        const std::string a = argv[i];
        auto value = [&](const char *flag, std::string &out) {
            const std::string prefix = std::string(flag) + "=";
            if (a.rfind(prefix, 0) != 0)
                return false;
            out = a.substr(prefix.size());
            return true;
        };
        std::string v;
        if (value("--avin_sizes", v))
            g_sizes = parseSizes(v);
        else if (value("--avin_envs", v))
            g_envs = std::max(1, std::atoi(v.c_str()));
        else if (value("--avin_train_steps", v))
            g_trainSteps = std::max(1, std::atoi(v.c_str()));
        else if (value("--avin_calls", v))
            g_calls = std::max(1, std::atoi(v.c_str()));
        else if (value("--avin_paths", v))
            g_paths = std::max(1, std::atoi(v.c_str()));
        else if (value("--avin_model", v))
            g_model = v;
        else if (value("--avin_rss", v))
            rssArch = v;
        else if (value("--avin_rss_model", v))
            rssModel = v;
        else if (value("--avin_golden", v))
            golden = v;
        else if (a == "--avin_no_rss")
            g_rss = false;
        else if (a == "--avin_profile")
            g_profile = true;
        else
            rest.push_back(argv[i]);
    }
    if (g_sizes.empty())
        g_sizes = {32};
    try
    {
        if (!rssArch.empty())
            return rssChild(rssArch, rssModel);
        if (!golden.empty())
        {
            writeGolden(golden);
            return 0;
        }

        for (int size : g_sizes)
            for (Arch arch : ARCHS)
                benchmark::RegisterBenchmark(("train/" + key(arch, size)).c_str(),
                                             [arch, size](benchmark::State &s) { trainStep(s, arch, size); })
                    ->Iterations(g_trainSteps)
                    ->Unit(benchmark::kMillisecond)
                    ->UseRealTime();
        for (int size : g_sizes)
            for (Arch arch : ARCHS)
                benchmark::RegisterBenchmark(("forward1/" + key(arch, size)).c_str(),
                                             [arch, size](benchmark::State &s) { forward1(s, arch, size); })
                    ->Iterations(g_calls)
                    ->Unit(benchmark::kMicrosecond)
                    ->UseRealTime();
        for (int size : g_sizes)
            for (Arch arch : ARCHS)
                for (bool shipped : {false, true})
                {
                    std::unique_ptr<Model> probe;
                    if (shipped && !shippedModel(arch, size, probe))
                        continue;
                    benchmark::RegisterBenchmark(
                        ("rollout/" + key(arch, size) + (shipped ? "/shipped" : "/untrained")).c_str(),
                        [arch, size, shipped](benchmark::State &s) { rolloutBench(s, arch, size, shipped); })
                        ->Iterations(1)
                        ->Unit(benchmark::kMillisecond)
                        ->UseRealTime();
                }

        int n = static_cast<int>(rest.size());
        benchmark::Initialize(&n, rest.data());
        if (benchmark::ReportUnrecognizedArguments(n, rest.data()))
            return 1;
        benchmark::RunSpecifiedBenchmarks();
        benchmark::Shutdown();

        if (g_rss)
            for (int size : g_sizes)
                for (Arch arch : ARCHS)
                {
                    auto &row = g_rows[key(arch, size)];
                    double peak = 0, base = 0;
                    if (measureRss(arch, size, false, peak, base))
                    {
                        row.rssMiB = peak;
                        row.rssBaselineMiB = base;
                    }
                    std::unique_ptr<Model> probe;
                    if (shippedModel(arch, size, probe) && measureRss(arch, size, true, peak, base))
                        row.rssShippedMiB = peak;
                }
        if (g_profile)
            for (int size : g_sizes)
                for (Arch arch : ARCHS)
                    profile(arch, size);
        printSummary();
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "bench_learning: %s\n", e.what());
        return 1;
    }
    return 0;
}
