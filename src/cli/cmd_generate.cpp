// avin generate: expert datasets (train / validation / test splits) for the paper's protocol.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include <unistd.h>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/grid/random.h"
#include "commands.h"

namespace avin::cli
{
    namespace
    {
        /** Before any work: the output folder exists (made if needed) and is writable, and no
         *  dataset file would be overwritten unless --force. */
        void prepareOutputs(const std::string &dir, bool force, const std::vector<std::string> &paths)
        {
            std::error_code ec;
            std::filesystem::create_directories(dir, ec);
            if (ec || !std::filesystem::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0)
                throw InputError("--out", "", "cannot write into '" + dir + "'" + (ec ? ": " + ec.message() : std::string()));
            for (const auto &p : paths)
                if (!force && std::filesystem::exists(std::filesystem::symlink_status(p, ec)))
                    throw InputError(p, "", "exists; pass --force to overwrite it, or choose another --out");
        }
    }  // namespace

    void addGenerateCommand(CLI::App &app)
    {
        struct Opts
        {
            std::string kind = "grid2d";
            int size = 32;
            int train = 5000, val = 715, test = 715;
            int tasks = 7;
            std::uint64_t seed = 1;
            int threads = 0;
            int corridor = 1;
            std::string outDir = "data";
            std::string footprint;
            double resolution = 0.2;
            bool quiet = false;
            bool cornerCutting = false;
            bool force = false;
            double memLimitMiB = 4096;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand("generate", "Generate expert datasets: <out>/<kind>_<size>_{train,val,test}.avds");
        cmd->add_option("--kind", o->kind, "grid2d (random obstacles) | maze2d | se2 (Centauro footprint)")->capture_default_str();
        cmd->add_option("--size", o->size, "map side S: even, 8..1024 (the paper: 16, 32, 64, 128)")->capture_default_str();
        cmd->add_option("--train", o->train, "training environments (0 = skip the split)")->capture_default_str();
        cmd->add_option("--val", o->val, "validation environments (0 = skip)")->capture_default_str();
        cmd->add_option("--test", o->test, "test environments (0 = skip)")->capture_default_str();
        cmd->add_option("--tasks", o->tasks, "tasks (goals) per environment")->capture_default_str();
        cmd->add_option("--seed", o->seed, "seed; each split uses a seed derived from it")->capture_default_str();
        cmd->add_option("--threads", o->threads, "worker threads (0 = all cores)")->capture_default_str();
        cmd->add_option("--corridor-width", o->corridor, "maze corridor width in cells")->capture_default_str();
        cmd->add_option("--footprint", o->footprint, "SE(2): footprint YAML (default: Centauro)");
        cmd->add_option("--resolution", o->resolution, "SE(2): metres per cell")->capture_default_str();
        cmd->add_option("--out", o->outDir, "output directory")->capture_default_str();
        cmd->add_flag("--corner-cutting", o->cornerCutting,
                      "2D: let diagonal moves pass between two blocked orthogonal cells (the authors' expert; "
                      "default: not allowed). Recorded in the files; use another --out");
        cmd->add_flag("--force", o->force, "overwrite existing dataset files (default: refuse)");
        cmd->add_option("--mem-limit", o->memLimitMiB,
                        "refuse a split whose estimated memory exceeds this many MiB (avin::data::estimateDatasetBytes)")
            ->capture_default_str();
        cmd->add_flag("--quiet", o->quiet, "no progress output");
        cmd->callback([o]() {
            for (const auto &[name, value] : {std::pair<const char *, int>{"--train", o->train}, {"--val", o->val},
                                              {"--test", o->test}, {"--threads", o->threads}})
                if (value < 0)
                    throw InputError(name, "", "must be >= 0, got " + std::to_string(value));
            data::GenerateOptions g;
            g.kind = data::parseKind(o->kind);
            g.size = o->size;
            g.tasksPerEnvironment = o->tasks;
            g.threads = o->threads;
            g.corridorWidth = o->corridor;
            g.cornerCutting = o->cornerCutting;
            g.resolution = o->resolution;
            if (!o->footprint.empty())
                g.footprint = grid::Footprint::loadYaml(o->footprint);
            if (!(o->memLimitMiB > 0) || !std::isfinite(o->memLimitMiB))
                throw InputError("--mem-limit", "", "must be a positive number of MiB");
            g.memoryLimitBytes = static_cast<std::uint64_t>(std::min(o->memLimitMiB, 1e12) * (1 << 20));
            const std::pair<const char *, int> splits[] = {{"train", o->train}, {"val", o->val}, {"test", o->test}};
            auto pathOf = [&](const char *split) {
                return o->outDir + "/" + o->kind + "_" + std::to_string(o->size) + "_" + split + ".avds";
            };
            std::vector<std::string> paths;
            for (const auto &[split, count] : splits)
                if (count > 0)
                {
                    g.numEnvironments = count;
                    data::validateGenerateOptions(g);  // every split, before the first is generated
                    paths.push_back(pathOf(split));
                }
            prepareOutputs(o->outDir, o->force, paths);
            for (int k = 0; k < 3; ++k)
            {
                const auto [split, count] = splits[k];
                if (count <= 0)
                    continue;
                g.numEnvironments = count;
                g.seed = grid::Rng::deriveSeed(o->seed, static_cast<std::uint64_t>(k));
                const auto t0 = std::chrono::steady_clock::now();
                if (!o->quiet && stderrIsTerminal())
                    g.progress = [split = split, t0](int done, int total) {
                        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                        const double rate = done > 0 ? done / el : 0.0;
                        std::fprintf(stderr, "\r  %-5s %6d / %d environments  %.0f env/s  ETA %s   ", split, done, total,
                                     rate, rate > 0 ? formatDuration((total - done) / rate).c_str() : "?");
                        if (done == total)
                            std::fprintf(stderr, "\n");
                    };
                const auto ds = data::generateDataset(g);
                const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                const std::string path = pathOf(split);
                data::saveDataset(ds, path);
                std::printf("%s: %zu environments, %zu tasks in %.2f s (%.0f env/s)\n", path.c_str(),
                            ds.environments.size(), ds.numTasks(), el, ds.environments.size() / std::max(el, 1e-9));
            }
        });
    }
}  // namespace avin::cli
