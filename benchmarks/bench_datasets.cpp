// Google Benchmark program for expert-dataset generation: avin::data::generateDataset throughput in
// environments per second, for the three 32 x 32 kinds (2D random rectangles, 2D mazes, SE(2)
// footprint worlds with the Centauro lattice), on one thread and on all hardware threads.
//
//   bench_datasets [--benchmark_min_time=1] [--benchmark_filter=se2] [--avin_envs=N]
//
// Each iteration generates the same dataset (fixed seed, N environments, 7 tasks each: the defaults of
// `avin generate`). Time is wall-clock (UseRealTime): with threads, CPU time would overstate the cost.
// Counters: env/s and tasks/s (rates over the wall time). After each benchmark the program prints a
// digest of the dataset it generated (maps, starts, goals, expert paths, cost bits) on stderr, so that
// two builds can be checked to produce the same bytes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "avin/data/dataset.h"

namespace
{
    using avin::data::DatasetKind;

    int g_envs = 0;  // --avin_envs: environments per iteration (0: the per-kind default below)

    struct Digest
    {
        std::uint64_t h{1469598103934665603ull};
        void add(std::uint64_t v)
        {
            for (int i = 0; i < 8; ++i)
            {
                h ^= (v >> (8 * i)) & 0xffu;
                h *= 1099511628211ull;
            }
        }
    };

    std::uint64_t digest(const avin::data::Dataset &ds)
    {
        Digest d;
        for (const auto &env : ds.environments)
        {
            for (int y = 0; y < env.map.height(); ++y)
                for (int x = 0; x < env.map.width(); ++x)
                    d.add(env.map.occupied(x, y) ? 1 : 0);
            d.add(static_cast<std::uint64_t>(env.start.x));
            d.add(static_cast<std::uint64_t>(env.start.y));
            d.add(static_cast<std::uint64_t>(env.start.h));
            for (const auto &t : env.tasks)
            {
                std::uint64_t bits;
                std::memcpy(&bits, &t.cost, sizeof bits);
                d.add(bits);
                d.add(t.path.size());
                for (const auto &p : t.path)
                    d.add((static_cast<std::uint64_t>(p.x) << 32) ^ (static_cast<std::uint64_t>(p.y) << 8) ^
                          static_cast<std::uint64_t>(p.h));
            }
        }
        return d.h;
    }

    void generate(benchmark::State &state, DatasetKind kind, int defaultEnvs, int threads, const std::string &name)
    {
        avin::data::GenerateOptions o;
        o.kind = kind;
        o.size = 32;
        o.numEnvironments = g_envs > 0 ? g_envs : defaultEnvs;
        o.tasksPerEnvironment = 7;
        o.seed = 20190622;
        o.threads = threads;
        std::uint64_t last = 0;
        std::size_t tasks = 0;
        for (auto _ : state)
        {
            const avin::data::Dataset ds = avin::data::generateDataset(o);
            benchmark::DoNotOptimize(ds.environments.data());
            tasks = ds.numTasks();
            state.PauseTiming();
            last = digest(ds);
            state.ResumeTiming();
        }
        const auto iters = static_cast<double>(state.iterations());
        state.counters["env/s"] = benchmark::Counter(iters * o.numEnvironments, benchmark::Counter::kIsRate);
        state.counters["tasks/s"] = benchmark::Counter(iters * static_cast<double>(tasks), benchmark::Counter::kIsRate);
        state.counters["threads"] = threads > 0 ? threads : static_cast<double>(std::max(1u, std::thread::hardware_concurrency()));
        static std::set<std::string> printed;  // the library calls a benchmark more than once
        if (printed.insert(name).second)
            std::fprintf(stderr, "bench_datasets: %s: %d environments, %zu tasks, digest %016llx\n", name.c_str(),
                         o.numEnvironments, tasks, static_cast<unsigned long long>(last));
    }
}  // namespace

int main(int argc, char **argv)
{
    std::vector<char *> args;
    for (int i = 0; i < argc; ++i)
    {
        const std::string a = argv[i];
        if (a.rfind("--avin_envs=", 0) == 0)
        {
            g_envs = std::max(1, std::atoi(a.c_str() + 12));
            continue;
        }
        args.push_back(argv[i]);
    }
    int n = static_cast<int>(args.size());
    benchmark::Initialize(&n, args.data());
    if (benchmark::ReportUnrecognizedArguments(n, args.data()))
        return 1;

    struct Kind
    {
        const char *name;
        DatasetKind kind;
        int envs;  // per iteration: enough work for several threads
    };
    const Kind kinds[] = {{"grid2d_32", DatasetKind::Grid2D, 64},
                          {"maze2d_32", DatasetKind::Maze2D, 64},
                          {"se2_32", DatasetKind::SE2, 16}};
    for (const auto &k : kinds)
        for (const int threads : {1, 0})
        {
            const std::string name = std::string("generate/") + k.name + (threads == 1 ? "/1_thread" : "/all_threads");
            benchmark::RegisterBenchmark(name.c_str(), [k, threads, name](benchmark::State &st) {
                generate(st, k.kind, k.envs, threads, name);
            })
                ->UseRealTime()
                ->Unit(benchmark::kMillisecond);
        }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
