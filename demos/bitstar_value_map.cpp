// bitstar_value_map: OMPL's BIT* with the AVIN value map as its cost-to-go heuristic
// (ValueMapObjective), next to BIT* with the plain path-length objective, on a map_server map.
// Prints the solution cost of each after the same time and draws the value map as a heat map with
// both paths into a PNG.
//
//   bitstar_value_map [map.yaml [model.pt [seconds [out.png]]]]
//   defaults: maps/depot.yaml, models/avin2d_grid2d_32.pt (+ .calib.json), 5 s, bitstar_value_map.png
//
// Uses only the public headers of avin_ompl and avin_learning (no Torch headers).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/util/Console.h>

#include "avin/grid/map_io.h"
#include "avin/grid/render.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/value_map_objective.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main(int argc, char **argv)
{
    const std::string mapPath = argc > 1 ? argv[1] : "maps/depot.yaml";
    const std::string modelPath = argc > 2 ? argv[2] : "models/avin2d_grid2d_32.pt";
    const double seconds = argc > 3 ? std::atof(argv[3]) : 5.0;
    const std::string pngPath = argc > 4 ? argv[4] : "bitstar_value_map.png";
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    try
    {
        const auto map = avin::grid::loadMapServer(mapPath);
        avin::planning::FootprintWorldOptions options;
        options.resolution = std::max(0.2, map.resolution());
        const avin::planning::FootprintProblem problem(map, avin::grid::Footprint::centauro(), options);
        const auto si = problem.spaceInformation();
        // Poses for depot.yaml (those of benchmarks/configs/default.cfg); pass your own map and edit these.
        const auto start = problem.state(2.0, 10.0, 0.0), goal = problem.state(16.9, 3.2, M_PI / 2);
        if (!si->isValid(start.get()) || !si->isValid(goal.get()))
        {
            std::fprintf(stderr, "the start or goal pose is in collision on this map\n");
            return 2;
        }

        // The value map: the network on windows along the 2D shortest path (8 calls), calibrated.
        const auto model = avin::learning::Model::load(modelPath);
        const auto calibration = avin::learning::ValueCalibration::load(modelPath + ".calib.json");
        calibration.checkModelFile(modelPath, modelPath + ".calib.json");
        const auto &frame = problem.frame();
        const auto valueMap = avin::planning::latticeValueMap(model, calibration, *problem.world(),
                                                              frame.nearestPose(start.get()), frame.nearestPose(goal.get()), 8);
        std::printf("value map: %d network calls, %.1f ms inference\n", valueMap->networkCalls(),
                    1e3 * valueMap->inferenceSeconds());

        auto run = [&](const ob::OptimizationObjectivePtr &objective, bool prune) {
            auto pdef = std::make_shared<ob::ProblemDefinition>(si);
            pdef->setStartAndGoalStates(start, goal);
            pdef->setOptimizationObjective(objective);
            auto bit = std::make_shared<og::BITstar>(si);
            bit->setPruning(prune);  // an inadmissible heuristic must not prune
            bit->setProblemDefinition(pdef);
            bit->setup();
            const auto status = bit->solve(ob::timedPlannerTerminationCondition(seconds));
            std::shared_ptr<og::PathGeometric> path;
            if (pdef->hasExactSolution())
                path = std::make_shared<og::PathGeometric>(*pdef->getSolutionPath()->as<og::PathGeometric>());
            std::printf("%-34s %-16s cost %s m\n", objective->getDescription().c_str(), status.asString().c_str(),
                        path ? std::to_string(path->length()).c_str() : "-");
            return path;
        };
        const auto plain = run(std::make_shared<ob::PathLengthOptimizationObjective>(si), true);
        const auto guided = run(std::make_shared<avin::planning::ValueMapObjective>(si, problem.world(), valueMap, goal.get()),
                                false);

        // The picture on the planning grid: value map (heat), plain BIT* (colour 1), guided (colour 0).
        avin::grid::MapRenderer renderer(problem.world()->grid, 4.0);
        renderer.drawMap();
        renderer.drawHeatMap(valueMap->field(), 0.6);
        auto draw = [&](const std::shared_ptr<og::PathGeometric> &path, int colour) {
            if (!path)
                return;
            std::vector<std::pair<double, double>> line;
            for (std::size_t i = 0; i < path->getStateCount(); ++i)
            {
                const auto *s = path->getState(i)->as<ob::SE2StateSpace::StateType>();
                double cx, cy;
                frame.toCellCoords(s->getX(), s->getY(), cx, cy);
                line.emplace_back(cx, cy);
            }
            renderer.drawPath(line, avin::grid::pathColour(colour), 2.0);
        };
        draw(plain, 1);
        draw(guided, 0);
        renderer.writePng(pngPath);
        std::printf("wrote %s (value map heat; guided path colour 0, plain colour 1)\n", pngPath.c_str());
        return 0;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
