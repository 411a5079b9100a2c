// avin plan: one query on a map with the expert planners (2D grid A* or SE(2) lattice A*).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "avin/grid/render.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"
#include "commands.h"

namespace avin::cli
{
    namespace
    {
        struct WorldPose
        {
            double x{0}, y{0}, theta{0};
        };

        WorldPose parsePose(const std::string &text, const char *what)
        {
            std::istringstream in(text);
            std::vector<double> v;
            std::string tok;
            while (std::getline(in, tok, ','))
            {
                try
                {
                    std::size_t used = 0;
                    v.push_back(std::stod(tok, &used));
                    if (used != tok.size() || !std::isfinite(v.back()))
                        throw std::invalid_argument("x");
                }
                catch (const std::exception &)
                {
                    throw InputError(std::string("--") + what, "", "'" + text + "' is not 'x,y' or 'x,y,theta' (metres, radians)");
                }
            }
            if (v.size() != 2 && v.size() != 3)
                throw InputError(std::string("--") + what, "", "'" + text + "' is not 'x,y' or 'x,y,theta' (metres, radians)");
            return WorldPose{v[0], v[1], v.size() == 3 ? v[2] : 0.0};
        }

        double elapsedMs(std::chrono::steady_clock::time_point t0)
        {
            return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        }
    }  // namespace

    void addPlanCommand(CLI::App &app)
    {
        struct Opts
        {
            std::string map, start, goal, png, footprint;
            std::string mode = "se2";
            std::string heuristic = "dijkstra2d_turn";
            double resolution = 0.0;
            bool cornerCutting = false;
        };
        auto o = std::make_shared<Opts>();
        auto *cmd = app.add_subcommand("plan", "Plan one query on a map (2D grid A* or SE(2) footprint lattice A*)");
        cmd->add_option("--map", o->map, "map: map_server .yaml, MovingAI .map, or .pgm/.png")->required();
        cmd->add_option("--start", o->start, "start 'x,y[,theta]' in metres/radians (map frame)")->required();
        cmd->add_option("--goal", o->goal, "goal 'x,y[,theta]'")->required();
        cmd->add_option("--mode", o->mode, "2d | se2")->capture_default_str();
        CLI::Option *resolutionOption = cmd->add_option(
            "--resolution", o->resolution,
            "plan at this cell size [m], at least the map's; the map is resampled conservatively (default: the map's "
            "for 2d, 0.2 for se2)");
        cmd->add_option("--heuristic", o->heuristic, "se2: zero | octile | octile_turn | dijkstra2d | dijkstra2d_turn | footprint2d | footprint2d_turn")
            ->capture_default_str();
        cmd->add_option("--footprint", o->footprint, "se2: footprint YAML (default: Centauro)");
        cmd->add_flag("--corner-cutting", o->cornerCutting, "2d: allow diagonal moves past obstacle corners");
        cmd->add_option("--png", o->png, "write a picture of the map and the path");
        cmd->callback([o, resolutionOption]() {
            if (resolutionOption->count() > 0 && !(std::isfinite(o->resolution) && o->resolution > 0))
                throw InputError("--resolution", "", "must be a positive cell size in metres, got " + resolutionOption->as<std::string>());
            grid::OccupancyGrid map = grid::loadAnyMap(o->map);
            if (o->mode != "2d" && o->mode != "se2")
                throw InputError("--mode", "", "'" + o->mode + "' is not 2d or se2");
            const bool se2 = o->mode == "se2";
            double res = resolutionOption->count() > 0 ? o->resolution : (se2 ? 0.2 : map.resolution());
            if (res < map.resolution() * (1 - 1e-9))
            {
                if (resolutionOption->count() > 0)
                    throw InputError("--resolution", "", std::to_string(res) + " m is finer than the map's " +
                                                             std::to_string(map.resolution()) + " m cells (a map cannot be refined)");
                res = map.resolution();  // the se2 default on a coarser map: plan at the map's cells
            }
            const double width = map.width() * map.resolution() / res, height = map.height() * map.resolution() / res;
            if (width < 2 || height < 2)
                throw InputError("--resolution", "", std::to_string(res) + " m leaves fewer than 2 x 2 cells of the " +
                                                         std::to_string(map.width()) + "x" + std::to_string(map.height()) +
                                                         " map");
            if (std::abs(res - map.resolution()) > map.resolution() * 1e-9)
            {
                std::printf("map %s: resampled from %.3f m to %.3f m cells (an occupied fine cell blocks its coarse cell)\n",
                            o->map.c_str(), map.resolution(), res);
                map = map.resampled(res);
            }
            const WorldPose s = parsePose(o->start, "start"), g = parsePose(o->goal, "goal");
            int sx, sy, gx, gy;
            map.worldToCell(s.x, s.y, sx, sy);
            map.worldToCell(g.x, g.y, gx, gy);
            auto checkInside = [&](int ix, int iy, const char *what, const WorldPose &p) {
                if (!map.inBounds(ix, iy))
                {
                    char b[256];
                    std::snprintf(b, sizeof b, "%s (%.3f, %.3f) is outside the map [%.3f, %.3f] x [%.3f, %.3f]", what, p.x,
                                  p.y, map.originX(), map.originX() + map.width() * map.resolution(), map.originY(),
                                  map.originY() + map.height() * map.resolution());
                    throw QueryError(b);
                }
            };
            checkInside(sx, sy, "start", s);
            checkInside(gx, gy, "goal", g);
            std::printf("map %s: %dx%d cells at %.3f m\n", o->map.c_str(), map.width(), map.height(), map.resolution());

            std::vector<std::pair<double, double>> drawn;
            std::vector<std::vector<std::pair<double, double>>> footprints;
            if (!se2)
            {
                const search::Grid2DEnvironment env(map, o->cornerCutting);
                if (!env.isFree(sx, sy))
                    throw QueryError("start cell (" + std::to_string(sx) + ", " + std::to_string(sy) + ") is occupied");
                if (!env.isFree(gx, gy))
                    throw QueryError("goal cell (" + std::to_string(gx) + ", " + std::to_string(gy) + ") is occupied");
                search::AStar<search::Grid2DEnvironment> astar(env);
                const auto t0 = std::chrono::steady_clock::now();
                const auto r = astar.solve(env.stateId(sx, sy), env.stateId(gx, gy), search::OctileHeuristic2D{&env, gx, gy});
                const double ms = elapsedMs(t0);
                if (!r.found)
                    std::printf("2D A*: no path (%zu expansions, %.3f ms)\n", r.stats.expansions, ms);
                else
                    std::printf("2D A*: path of %zu cells, length %.3f m, %zu expansions, %.3f ms\n", r.path.size(),
                                r.cost * map.resolution(), r.stats.expansions, ms);
                for (int st : r.path)
                    drawn.emplace_back(env.cellX(st) + 0.5, env.cellY(st) + 0.5);
            }
            else
            {
                const auto fp = o->footprint.empty() ? grid::Footprint::centauro() : grid::Footprint::loadYaml(o->footprint);
                auto geom = std::make_shared<search::SE2LatticeGeometry>(fp, map.resolution(), 16);
                const search::SE2LatticeEnvironment env(map, geom);
                const int sh = geom->nearestHeading(s.theta), gh = geom->nearestHeading(g.theta);
                if (!env.poseValid(sx, sy, sh))
                    throw QueryError("start pose (cell " + std::to_string(sx) + ", " + std::to_string(sy) + ", heading " +
                                     std::to_string(sh) + ") is in collision");
                if (!env.poseValid(gx, gy, gh))
                    throw QueryError("goal pose (cell " + std::to_string(gx) + ", " + std::to_string(gy) + ", heading " +
                                     std::to_string(gh) + ") is in collision");
                const auto kind = search::SE2Heuristic::parse(o->heuristic);
                const auto t0 = std::chrono::steady_clock::now();
                const search::SE2Heuristic h(env, gx, gy, gh, kind);
                const double hMs = elapsedMs(t0);
                search::AStar<search::SE2LatticeEnvironment> astar(env);
                const auto t1 = std::chrono::steady_clock::now();
                const auto r = astar.solve(env.stateId(sx, sy, sh), env.stateId(gx, gy, gh), h);
                const double ms = elapsedMs(t1);
                if (!r.found)
                    std::printf("SE(2) lattice A* (%s): no path (%zu expansions, %.3f ms + heuristic %.3f ms)\n",
                                o->heuristic.c_str(), r.stats.expansions, ms, hMs);
                else
                    std::printf("SE(2) lattice A* (%s): %zu poses, cost %.3f m, %zu expansions, %.3f ms search + %.3f ms "
                                "heuristic (%.2f M expansions/s)\n",
                                o->heuristic.c_str(), r.path.size(), r.cost * map.resolution(), r.stats.expansions, ms, hMs,
                                r.stats.expansions / std::max(ms, 1e-6) / 1e3);
                std::size_t k = 0;
                for (int st : r.path)
                {
                    const double cx = env.cellX(st) + 0.5, cy = env.cellY(st) + 0.5;
                    drawn.emplace_back(cx, cy);
                    if (k++ % 4 == 0 || k == r.path.size())
                    {
                        // Footprint outlines along the path, in cell units.
                        const auto corners = fp.corners(cx * map.resolution(), cy * map.resolution(),
                                                        geom->headingAngle(env.heading(st)));
                        for (std::size_t b = 0; b + 3 < corners.size(); b += 4)
                        {
                            std::vector<std::pair<double, double>> poly;
                            for (std::size_t c = b; c < b + 4; ++c)
                                poly.emplace_back(corners[c].first / map.resolution(), corners[c].second / map.resolution());
                            footprints.push_back(poly);
                        }
                        std::vector<std::pair<double, double>> body;
                        for (std::size_t b = 0; b + 3 < corners.size(); b += 4)
                            body.emplace_back((corners[b].first + corners[b + 2].first) / 2 / map.resolution(),
                                              (corners[b].second + corners[b + 2].second) / 2 / map.resolution());
                        footprints.push_back(body);
                    }
                }
            }
            if (!o->png.empty())
            {
                grid::MapRenderer r(map);
                r.drawMap();
                for (const auto &poly : footprints)
                    r.drawPolygon(poly, grid::RGB{120, 120, 220}, 1.0);
                r.drawPath(drawn, grid::pathColour(0), 2.5);
                r.drawMarker(sx + 0.5, sy + 0.5, grid::RGB{220, 30, 30}, 6);
                r.drawMarker(gx + 0.5, gy + 0.5, grid::RGB{30, 170, 30}, 6);
                r.writePng(o->png);
                std::printf("wrote %s\n", o->png.c_str());
            }
        });
    }
}  // namespace avin::cli
