#include "avin/ompl/grid2d_astar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/String.h>

#include "planner_common.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    namespace
    {
        void writeXY(ob::State *s, double x, double y)
        {
            auto *r = s->as<ob::RealVectorStateSpace::StateType>();
            r->values[0] = x;
            r->values[1] = y;
        }
        void readXY(const ob::State *s, double &x, double &y)
        {
            const auto *r = s->as<ob::RealVectorStateSpace::StateType>();
            x = r->values[0];
            y = r->values[1];
        }
    }  // namespace

    Grid2DAStar::Grid2DAStar(const ob::SpaceInformationPtr &si, GridPtr grid)
      : DiscreteSearchPlanner(si, "Grid2DAStar"), givenGrid_(std::move(grid))
    {
        specs_.recognizedGoal = ob::GOAL_SAMPLEABLE_REGION;
        specs_.approximateSolutions = true;
        specs_.optimizingPaths = true;
        specs_.directed = true;
        declareParam<bool>("corner_cutting", this, &Grid2DAStar::setCornerCutting, &Grid2DAStar::getCornerCutting,
                           "0,1");
    }

    Grid2DAStar::~Grid2DAStar() = default;

    void Grid2DAStar::setGrid(GridPtr grid)
    {
        givenGrid_ = std::move(grid);
        setup_ = false;
    }

    void Grid2DAStar::setCornerCutting(bool allow)
    {
        if (allow != cornerCutting_)
        {
            cornerCutting_ = allow;
            env_.reset();  // rebuilt at the next solve()
            astar_.reset();
        }
    }

    void Grid2DAStar::setup()
    {
        Planner::setup();
        setupError_.clear();
        grid_ = givenGrid_;
        if (!grid_)
        {
            const auto checker = std::dynamic_pointer_cast<GridValidityChecker>(si_->getStateValidityChecker());
            if (checker)
                grid_ = checker->grid();
        }
        if (!grid_)
            setupError_ =
                "no grid: give one to the constructor or setGrid(), or use a GridValidityChecker "
                "(Grid2DProblem)";
        else if (si_->getStateSpace()->getType() != ob::STATE_SPACE_REAL_VECTOR || si_->getStateDimension() != 2)
            setupError_ = "the state space must be a RealVectorStateSpace(2)";
        if (!setupError_.empty())
        {
            OMPL_ERROR("%s: %s", getName().c_str(), setupError_.c_str());
            return;
        }
        frame_ = LatticeFrame::fromGrid(*grid_, 1);
        env_.reset();
        astar_.reset();
    }

    bool Grid2DAStar::findAnchor(const ob::State *state, bool fromState, int &ix, int &iy, bool &exact,
                                 bool &anyFree) const
    {
        double x, y;
        readXY(state, x, y);
        int cx, cy;
        frame_.cellOf(x, y, cx, cy);
        struct Candidate
        {
            double distance;
            int ix, iy;
        };
        std::vector<Candidate> candidates;
        ob::State *tmp = si_->allocState();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
            {
                if (!env_->isFree(cx + dx, cy + dy))
                    continue;
                double px, py;
                frame_.cellCenter(cx + dx, cy + dy, px, py);
                writeXY(tmp, px, py);
                candidates.push_back({si_->distance(state, tmp), cx + dx, cy + dy});
            }
        std::stable_sort(candidates.begin(), candidates.end(),
                         [](const Candidate &a, const Candidate &b) { return a.distance < b.distance; });
        anyFree = !candidates.empty();
        exact = false;
        bool found = false;
        for (const auto &c : candidates)
        {
            double px, py;
            frame_.cellCenter(c.ix, c.iy, px, py);
            writeXY(tmp, px, py);
            if (c.distance <= detail::SAME_STATE_DISTANCE)
                exact = found = true;
            else
                found = fromState ? si_->checkMotion(state, tmp) : si_->checkMotion(tmp, state);
            if (found)
            {
                ix = c.ix;
                iy = c.iy;
                break;
            }
        }
        if (!found && anyFree)
        {
            ix = candidates.front().ix;
            iy = candidates.front().iy;
        }
        si_->freeState(tmp);
        return found;
    }

    ob::PlannerStatus Grid2DAStar::solveImpl(const ob::PlannerTerminationCondition &ptc)
    {
        checkValidity();
        freeMemory();
        beginQuery();
        if (!grid_ || !setupError_.empty())
        {
            OMPL_ERROR("%s: not configured: %s", getName().c_str(), setupError_.c_str());
            return ob::PlannerStatus::CRASH;
        }
        if (!env_)
        {
            env_ = std::make_unique<search::Grid2DEnvironment>(*grid_, cornerCutting_);
            astar_ = std::make_unique<search::AStar<search::Grid2DEnvironment>>(*env_);
            const auto mv = std::dynamic_pointer_cast<GridMotionValidator>(si_->getMotionValidator());
            if (mv && mv->getAllowCornerCutting() != cornerCutting_)
                OMPL_WARN("%s: corner_cutting=%d but the motion validator has corner cutting %s", getName().c_str(),
                          cornerCutting_ ? 1 : 0, mv->getAllowCornerCutting() ? "on" : "off");
        }
        const ob::State *start = nullptr, *target = nullptr;
        ob::PlannerStatus status;
        if (!findStartAndTarget(start, target, status))
            return status;

        int sx = 0, sy = 0, gx = 0, gy = 0;
        bool startExact = false, goalExact = false, anyFree = false;
        if (!findAnchor(start, true, sx, sy, startExact, anyFree))
        {
            OMPL_ERROR("%s: no free cell next to the start is reachable by a valid motion", getName().c_str());
            return ob::PlannerStatus::INVALID_START;
        }
        const bool goalConnects = findAnchor(target, false, gx, gy, goalExact, anyFree);
        if (!goalConnects && !anyFree)
        {
            OMPL_ERROR("%s: no free cell next to the goal", getName().c_str());
            return ob::PlannerStatus::INVALID_GOAL;
        }
        if (ptc)
            return ob::PlannerStatus::TIMEOUT;

        const search::Grid2DEnvironment &env = *env_;
        const int startId = env.stateId(sx, sy), goalId = env.stateId(gx, gy);
        // Closest expanded cell to the target state (the end of an approximate solution), Euclidean.
        double tx, ty;
        readXY(target, tx, ty);
        int best = startId;
        double bestDistance = std::numeric_limits<double>::infinity();
        std::size_t popped = 0;
        auto isGoal = [&](int s)
        {
            expansions_.store(++popped, std::memory_order_relaxed);
            if (s == goalId)
                return true;
            double px, py;
            frame_.cellCenter(env.cellX(s), env.cellY(s), px, py);
            const double d = std::sqrt((px - tx) * (px - tx) + (py - ty) * (py - ty));
            if (d < bestDistance)
            {
                bestDistance = d;
                best = s;
            }
            return false;
        };
        GridQuery query{startId, goalId, gx, gy, target, isGoal, &best, {}};
        query.options.weight = weight_;
        query.options.checkInterval = detail::CHECK_INTERVAL;
        query.options.stop = [&ptc] { return ptc(); };
        const auto t0 = std::chrono::steady_clock::now();
        const GridOutcome outcome = searchGrid(query);
        searchTime_ = detail::secondsSince(t0);
        const search::SearchResult &result = outcome.result;
        expansions_ = result.stats.expansions;

        const bool reached = result.found;
        const std::vector<int> &ids = outcome.ids;
        if (ids.empty())
            return result.stopped ? ob::PlannerStatus::TIMEOUT : ob::PlannerStatus::APPROXIMATE_SOLUTION;
        const bool appendGoal = reached && goalConnects;
        const auto path = anchoredPath(start, ids.size(), startExact, goalExact, target, appendGoal,
                                       [&](std::size_t i, ob::State *state)
                                       {
                                           double px, py;
                                           frame_.cellCenter(env.cellX(ids[i]), env.cellY(ids[i]), px, py);
                                           writeXY(state, px, py);
                                       });

        const bool approximate = addSolution(path, appendGoal);
        OMPL_INFORM("%s: %s solution with %zu states, length %.4f, %zu expansions (%.3f ms)", getName().c_str(),
                    approximate ? "approximate" : "exact", path->getStateCount(), path->length(),
                    result.stats.expansions, 1e3 * getSearchTime());
        return {true, approximate};
    }

    Grid2DAStar::GridOutcome Grid2DAStar::searchGrid(const GridQuery &q)
    {
        GridOutcome out;
        out.result = astar_->solve(q.startId, q.isGoal, search::OctileHeuristic2D{env_.get(), q.goalX, q.goalY}, q.options);
        out.ids = out.result.found ? out.result.path : astar_->pathTo(*q.nearest);
        return out;
    }

}  // namespace avin::planning
