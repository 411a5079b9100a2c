// plan_lattice: plan a Centauro path on a map_server map with LatticeAStar through OMPL's
// SimpleSetup, print it, and draw it (with the wheel footprints along it) into a PNG.
//
//   plan_lattice [map.yaml [footprint.yaml [out.png]]]
//   defaults: maps/depot.yaml, the built-in Centauro footprint, plan_lattice.png
//
// Copy this file as the start of your own program: it uses only the public headers of avin_ompl.
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "avin/grid/footprint.h"
#include "avin/grid/map_io.h"
#include "avin/grid/render.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/lattice_astar.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main(int argc, char **argv)
{
    const std::string mapPath = argc > 1 ? argv[1] : "maps/depot.yaml";
    const std::string footprintPath = argc > 2 ? argv[2] : "";
    const std::string pngPath = argc > 3 ? argv[3] : "plan_lattice.png";
    ompl::msg::setLogLevel(ompl::msg::LOG_INFO);  // OMPL 1.5.2 starts at LOG_DEBUG
    try
    {
        // 1. The world: a map_server map (0.05 m cells for depot) planned at the paper's 0.2 m cells
        //    (resampled conservatively), and the robot's wheel contact boxes.
        const avin::grid::OccupancyGrid map = avin::grid::loadMapServer(mapPath);
        const avin::grid::Footprint footprint =
            footprintPath.empty() ? avin::grid::Footprint::centauro() : avin::grid::Footprint::loadYaml(footprintPath);
        avin::planning::FootprintWorldOptions options;
        options.resolution = std::max(0.2, map.resolution());
        const avin::planning::FootprintProblem problem(map, footprint, options);
        const auto &frame = problem.frame();
        std::printf("map %s: %dx%d cells at %.3f m, planning on %dx%d cells at %.3f m\n", mapPath.c_str(), map.width(),
                    map.height(), map.resolution(), frame.width(), frame.height(), frame.resolution());

        // 2. The OMPL problem: SE(2) states in metres and radians. These poses suit depot.yaml; pass
        //    your own for other maps.
        og::SimpleSetup ss(problem.spaceInformation());
        const auto start = problem.state(2.1, 8.1, M_PI / 2);
        const auto goal = problem.state(28.1, 2.1, 0.0);
        if (!ss.getSpaceInformation()->isValid(start.get()) || !ss.getSpaceInformation()->isValid(goal.get()))
        {
            std::fprintf(stderr, "the start or goal pose is in collision on this map\n");
            return 2;
        }
        ss.setStartAndGoalStates(start, goal);

        // 3. The planner, configured through OMPL's parameter interface (as Benchmark and cfg files do).
        auto planner = std::make_shared<avin::planning::LatticeAStar>(ss.getSpaceInformation());
        planner->params().setParam("heuristic", "dijkstra2d_turn");
        ss.setPlanner(planner);

        const ob::PlannerStatus status = ss.solve(30.0);
        std::printf("status: %s\n", status.asString().c_str());
        if (!ss.haveSolutionPath())
            return 1;
        const og::PathGeometric &path = ss.getSolutionPath();
        std::printf(
            "path: %zu states, length %.3f m (lattice cost %.3f m), %zu expansions, %.2f ms search + %.2f ms "
            "heuristic, %s\n",
            path.getStateCount(), path.length(), planner->getLatticeCost(), planner->getExpansions(),
            1e3 * planner->getSearchTime(), 1e3 * planner->getHeuristicTime(),
            path.check() ? "valid under the FCL motion validator" : "INVALID");

        // 4. The picture, on the original (fine) map; drawing coordinates are that map's cells.
        avin::grid::MapRenderer renderer(map);
        renderer.drawMap();
        auto toCells = [&](double x, double y)
        { return std::make_pair((x - map.originX()) / map.resolution(), (y - map.originY()) / map.resolution()); };
        std::vector<std::pair<double, double>> line;
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
        {
            const auto *s = path.getState(i)->as<ob::SE2StateSpace::StateType>();
            line.push_back(toCells(s->getX(), s->getY()));
            if (i % 6 != 0 && i + 1 != path.getStateCount())
                continue;
            // The four wheel boxes, and the outline through the wheel centres.
            const auto corners = footprint.corners(s->getX(), s->getY(), s->getYaw());
            std::vector<std::pair<double, double>> body;
            for (std::size_t b = 0; b + 3 < corners.size(); b += 4)
            {
                std::vector<std::pair<double, double>> box;
                for (std::size_t c = b; c < b + 4; ++c)
                    box.push_back(toCells(corners[c].first, corners[c].second));
                renderer.drawPolygon(box, avin::grid::RGB{40, 40, 160}, 1.5);
                body.push_back(toCells(0.5 * (corners[b].first + corners[b + 2].first),
                                       0.5 * (corners[b].second + corners[b + 2].second)));
            }
            renderer.drawPolygon(body, avin::grid::RGB{150, 150, 230}, 1.0);
        }
        renderer.drawPath(line, avin::grid::pathColour(0), 2.0);
        const auto s0 = toCells(start->getX(), start->getY()), g0 = toCells(goal->getX(), goal->getY());
        renderer.drawMarker(s0.first, s0.second, avin::grid::RGB{220, 30, 30}, 5);
        renderer.drawMarker(g0.first, g0.second, avin::grid::RGB{30, 170, 30}, 5);
        renderer.writePng(pngPath);
        std::printf("wrote %s\n", pngPath.c_str());
        return 0;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
