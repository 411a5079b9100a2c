// Plans one SE(2) footprint query through the installed package with the three kinds of planner
// this library adds to OMPL (lattice A*, AVIN-guided search, the AVIN rollout), each through
// ompl::geometric::SimpleSetup; exits 0 only if every path is valid and A* and the guided search
// (bound 1) find the same optimal cost.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <avin/grid/footprint.h>
#include <avin/grid/occupancy_grid.h>
#include <avin/ompl/avin_guided_search.h>
#include <avin/ompl/avin_rollout.h>
#include <avin/ompl/footprint_problem.h>
#include <avin/ompl/lattice_astar.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

namespace
{
    struct Outcome
    {
        bool solved{false}, exact{false}, valid{false};
        double length{0};
    };

    Outcome plan(avin::planning::FootprintProblem &problem, const ompl::base::PlannerPtr &planner)
    {
        ompl::geometric::SimpleSetup ss(problem.spaceInformation());
        ss.setStartAndGoalStates(problem.latticeState(6, 6, 0), problem.latticeState(26, 24, 4));
        ss.setPlanner(planner);
        const ompl::base::PlannerStatus status = ss.solve(20.0);
        Outcome o;
        o.solved = bool(status);
        o.exact = status == ompl::base::PlannerStatus::EXACT_SOLUTION;
        if (o.solved)
        {
            o.valid = ss.getSolutionPath().check();
            o.length = ss.getSolutionPath().length();
        }
        std::printf("downstream_ompl: %-18s %-20s valid=%d length=%.4f\n", planner->getName().c_str(),
                    status.asString().c_str(), o.valid, o.length);
        return o;
    }
}  // namespace

int main()
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    using namespace avin;
    grid::OccupancyGrid map(32, 32, 0.2);
    for (int y = 0; y < 22; ++y)  // a wall with a gap at the top
        for (int x = 15; x < 17; ++x)
            map.set(x, y, true);
    planning::FootprintProblem problem(map, grid::Footprint::centauro());
    const std::string models = AVIN_MODELS_DIR;

    const Outcome astar = plan(problem, std::make_shared<planning::LatticeAStar>(problem.spaceInformation()));

    auto guided = std::make_shared<planning::AVINGuidedSearch>(problem.spaceInformation());
    guided->params().setParam("model", models + "/avin2d_grid2d_32.pt");
    guided->params().setParam("bound", "1");
    const Outcome focal = plan(problem, guided);

    auto rollout = std::make_shared<planning::AVINRollout>(problem.spaceInformation());
    rollout->params().setParam("model", models + "/avinse2_se2_32.pt");
    const Outcome pure = plan(problem, rollout);  // the paper's pure policy may fail: exact or not, valid

    const bool ok = astar.exact && astar.valid && focal.exact && focal.valid &&
                    std::abs(astar.length - focal.length) < 1e-6 && pure.solved && pure.valid;
    std::printf("downstream_ompl: %s\n", ok ? "ok" : "FAILED");
    return ok ? 0 : 1;
}
