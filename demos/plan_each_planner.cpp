// plan_each_planner: one SE(2) footprint query on a map_server map with every planner of this
// library and two stock OMPL planners, through OMPL's SimpleSetup; prints a line per planner and
// draws all paths, the wheel footprints along the lattice optimum and the AVIN value map (heat) into
// one PNG.
//
//   plan_each_planner [map.yaml [out.png [seconds]]]
//   defaults: maps/depot.yaml, plan_each_planner.png, 3 s per planner
//
// The learned planners take the shipped models (models/avin2d_grid2d_32.pt with its calibration
// for the AVIN guide, models/avinse2_se2_32.pt for the AVIN-SE2 policy), relative to the working
// directory: run it from the repository root. Uses only public headers (no Torch headers).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "avin/grid/map_io.h"
#include "avin/grid/render.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/ompl/avin_guided_search.h"
#include "avin/ompl/avin_rollout.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/lattice_astar.h"
#include "avin/ompl/value_map_objective.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using avin::planning::AVINGuidedSearch;

int main(int argc, char **argv)
{
    const std::string mapPath = argc > 1 ? argv[1] : "maps/depot.yaml";
    const std::string pngPath = argc > 2 ? argv[2] : "plan_each_planner.png";
    const double seconds = argc > 3 ? std::atof(argv[3]) : 3.0;
    const std::string model2D = "models/avin2d_grid2d_32.pt", modelSE2 = "models/avinse2_se2_32.pt";
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    try
    {
        const auto map = avin::grid::loadMapServer(mapPath);
        avin::planning::FootprintWorldOptions options;
        options.resolution = std::max(0.2, map.resolution());
        const avin::planning::FootprintProblem problem(map, avin::grid::Footprint::centauro(), options);
        const auto si = problem.spaceInformation();
        const auto &frame = problem.frame();
        // Poses for depot.yaml (those of benchmarks/configs/default.cfg); edit them for your map.
        const auto start = problem.state(2.0, 10.0, 0.0), goal = problem.state(16.9, 3.2, M_PI / 2);
        if (!si->isValid(start.get()) || !si->isValid(goal.get()))
        {
            std::fprintf(stderr, "the start or goal pose is in collision on this map\n");
            return 2;
        }

        struct Entry
        {
            std::string label;
            std::function<ob::PlannerPtr()> make;
        };
        auto guided = [&](const std::string &mode, const std::string &model) {
            auto g = std::make_shared<AVINGuidedSearch>(si);
            g->params().setParam("mode", mode);
            g->params().setParam("model", model);
            return ob::PlannerPtr(g);
        };
        const std::vector<Entry> planners = {
            {"LatticeAStar", [&] { return ob::PlannerPtr(std::make_shared<avin::planning::LatticeAStar>(si)); }},
            {"AVINGuided focal", [&] { return guided("focal", model2D); }},
            {"AVINGuided weighted", [&] { return guided("weighted", model2D); }},
            {"AVINGuided repair", [&] { return guided("repair", modelSE2); }},
            {"AVINRollout",
             [&] {
                 auto r = std::make_shared<avin::planning::AVINRollout>(si);
                 r->setModel(modelSE2);
                 return ob::PlannerPtr(r);
             }},
            {"RRTConnect", [&] { return ob::PlannerPtr(std::make_shared<og::RRTConnect>(si)); }},
            {"BIT*", [&] { return ob::PlannerPtr(std::make_shared<og::BITstar>(si)); }},
        };

        avin::grid::MapRenderer renderer(problem.world()->grid, 4.0);
        renderer.drawMap();
        {
            // The AVIN value map of this query (8 network calls along the 2D shortest path), as heat.
            const auto model = avin::learning::Model::load(model2D);
            const auto calibration = avin::learning::ValueCalibration::load(model2D + ".calib.json");
            calibration.checkModel(model, model2D + ".calib.json");
            calibration.checkModelFile(model2D, model2D + ".calib.json");
            const auto valueMap = avin::planning::latticeValueMap(model, calibration, *problem.world(),
                                                                  frame.nearestPose(start.get()),
                                                                  frame.nearestPose(goal.get()), 8);
            renderer.drawHeatMap(valueMap->field(), 0.5);
        }
        std::printf("%-22s %-22s %10s %10s %10s  colour\n", "planner", "status", "time [s]", "length [m]", "valid");
        for (std::size_t i = 0; i < planners.size(); ++i)
        {
            og::SimpleSetup ss(si);
            ss.setStartAndGoalStates(start, goal);
            ss.setPlanner(planners[i].make());
            const ob::PlannerStatus status = ss.solve(seconds);
            const double time = ss.getLastPlanComputationTime();
            const bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
            if (!ss.haveSolutionPath())
            {
                std::printf("%-22s %-22s %10.4f %10s %10s\n", planners[i].label.c_str(), status.asString().c_str(), time,
                            "-", "-");
                continue;
            }
            const og::PathGeometric &path = ss.getSolutionPath();
            std::printf("%-22s %-22s %10.4f %10.3f %10s  %zu\n", planners[i].label.c_str(), status.asString().c_str(), time,
                        path.length(), path.check() ? "yes" : "NO", i);
            std::vector<std::pair<double, double>> line;
            for (std::size_t k = 0; k < path.getStateCount(); ++k)
            {
                const auto *s = path.getState(k)->as<ob::SE2StateSpace::StateType>();
                double cx, cy;
                frame.toCellCoords(s->getX(), s->getY(), cx, cy);
                line.emplace_back(cx, cy);
                // The wheel footprints along the lattice optimum (every 6th state).
                if (i != 0 || !exact || (k % 6 != 0 && k + 1 != path.getStateCount()))
                    continue;
                const auto corners = problem.world()->footprint.corners(s->getX(), s->getY(), s->getYaw());
                for (std::size_t b = 0; b + 3 < corners.size(); b += 4)
                {
                    std::vector<std::pair<double, double>> box;
                    for (std::size_t c = b; c < b + 4; ++c)
                    {
                        double bx, by;
                        frame.toCellCoords(corners[c].first, corners[c].second, bx, by);
                        box.emplace_back(bx, by);
                    }
                    renderer.drawPolygon(box, avin::grid::RGB{40, 40, 160}, 1.0);
                }
            }
            renderer.drawPath(line, avin::grid::pathColour(static_cast<int>(i)), 2.0);
        }
        double sx, sy, gx, gy;
        frame.toCellCoords(start->getX(), start->getY(), sx, sy);
        frame.toCellCoords(goal->getX(), goal->getY(), gx, gy);
        renderer.drawMarker(sx, sy, avin::grid::RGB{220, 30, 30}, 5);
        renderer.drawMarker(gx, gy, avin::grid::RGB{30, 170, 30}, 5);
        renderer.writePng(pngPath);
        std::printf("wrote %s (AVIN value map as heat; path colours as listed; start red, goal green)\n",
                    pngPath.c_str());
        return 0;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
