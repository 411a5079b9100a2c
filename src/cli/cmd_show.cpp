// avin show: render one environment of a dataset (map, start, goals, expert paths) as PNG.
#include <cstdio>

#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/grid/error.h"
#include "avin/grid/render.h"
#include "commands.h"

namespace avin::cli
{
    void addShowCommand(CLI::App &app)
    {
        struct Opts
        {
            std::string dataset, png;
            int index = 0;
            int window = 0;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand("show", "Print a dataset's summary and render one environment with its expert paths");
        cmd->add_option("dataset", o->dataset, "dataset file (.avds)")->required();
        cmd->add_option("--index", o->index, "environment index")->capture_default_str();
        cmd->add_option("--png", o->png, "output PNG");
        cmd->add_option("--window", o->window,
                        "also print how many tasks keep the goal inside a robot-centred window of this side, at the "
                        "start and along the whole expert path (an upper bound for window-only policies)");
        cmd->callback([o]() {
            const auto ds = data::loadDataset(o->dataset);
            std::printf("%s: kind %s, %dx%d, %zu environments, %zu tasks, seed %llu%s%s%s\n", o->dataset.c_str(),
                        data::kindName(ds.kind), ds.size, ds.size, ds.environments.size(), ds.numTasks(),
                        static_cast<unsigned long long>(ds.seed), ds.footprint.empty() ? "" : ", footprint ",
                        ds.footprint.c_str(), ds.cornerCutting ? ", corner cutting allowed" : "");
            if (o->window != 0)
            {
                const auto v = data::goalVisibility(ds, o->window);
                std::printf("goal inside the %d-cell window: %.1f %% of %zu tasks at the start, %.1f %% along the whole "
                            "expert path\n",
                            o->window, 100 * v.atStart, v.tasks, 100 * v.alongExpertPath);
            }
            if (o->png.empty())
                return;
            if (o->index < 0 || o->index >= static_cast<int>(ds.environments.size()))
                throw InputError("--index", "", std::to_string(o->index) + " is outside 0.." +
                                                    std::to_string(static_cast<int>(ds.environments.size()) - 1));
            const auto &env = ds.environments[static_cast<std::size_t>(o->index)];
            grid::MapRenderer r(env.map);
            r.drawMap();
            int i = 0;
            for (const auto &t : env.tasks)
            {
                std::vector<std::pair<double, double>> pts;
                for (const auto &p : t.path)
                    pts.emplace_back(p.x + 0.5, p.y + 0.5);
                r.drawPath(pts, grid::pathColour(i++), 2.0);
                r.drawMarker(t.goal.x + 0.5, t.goal.y + 0.5, grid::RGB{30, 170, 30}, 4);
            }
            r.drawMarker(env.start.x + 0.5, env.start.y + 0.5, grid::RGB{220, 30, 30}, 6);
            r.writePng(o->png);
            std::printf("wrote %s\n", o->png.c_str());
        });
    }
}  // namespace avin::cli
