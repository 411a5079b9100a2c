#include "avin/ompl/lattice_astar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/String.h>

#include "avin/ompl/footprint_validity_checker.h"
#include "planner_common.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    LatticeAStar::LatticeAStar(const ob::SpaceInformationPtr &si, FootprintWorldPtr world)
      : DiscreteSearchPlanner(si, "LatticeAStar")
      , givenWorld_(std::move(world))
      , latticeCost_(std::numeric_limits<double>::quiet_NaN())
    {
        specs_.recognizedGoal = ob::GOAL_SAMPLEABLE_REGION;
        specs_.approximateSolutions = true;
        specs_.optimizingPaths = true;  // optimal on the lattice (weight 1)
        specs_.directed = true;

        declareParam<std::string>("heuristic", this, &LatticeAStar::setHeuristic, &LatticeAStar::getHeuristic,
                                  search::SE2Heuristic::names());
        addPlannerProgressProperty("heuristic time REAL", [this] { return ompl::toString(getHeuristicTime()); });
        addPlannerProgressProperty("field cells INTEGER", [this] { return std::to_string(getFieldCells()); });
    }

    LatticeAStar::~LatticeAStar() = default;

    void LatticeAStar::setWorld(FootprintWorldPtr world)
    {
        givenWorld_ = std::move(world);
        setup_ = false;  // the lattice changes: setup() must run again
    }

    void LatticeAStar::setHeuristic(const std::string &name)
    {
        try
        {
            heuristic_ = search::SE2Heuristic::parse(name);
        }
        catch (const std::exception &e)
        {
            // std::invalid_argument: what OMPL's SpecificParam::setValue turns into "return false".
            throw std::invalid_argument(e.what());
        }
    }

    std::string LatticeAStar::getHeuristic() const
    {
        return search::SE2Heuristic::name(heuristic_);
    }

    void LatticeAStar::setup()
    {
        Planner::setup();
        setupError_.clear();
        world_ = givenWorld_;
        if (!world_)
        {
            const auto checker = std::dynamic_pointer_cast<FootprintValidityChecker>(si_->getStateValidityChecker());
            if (checker)
                world_ = checker->world();
        }
        if (!world_)
            setupError_ =
                "no FootprintWorld: give one to the constructor or setWorld(), or use a "
                "FootprintValidityChecker (FootprintProblem)";
        else if (si_->getStateSpace()->getType() != ob::STATE_SPACE_SE2)
            setupError_ = "the state space must be an SE2StateSpace";
        if (!setupError_.empty())
        {
            // Not thrown: Benchmark calls setup() outside its try block; solve() reports CRASH.
            OMPL_ERROR("%s: %s", getName().c_str(), setupError_.c_str());
            astar_.reset();
            return;
        }
        const auto *space = si_->getStateSpace()->as<ob::CompoundStateSpace>();
        if (std::abs(space->getSubspaceWeight(1) - world_->wheelRadius()) > 1e-9 * world_->wheelRadius())
            OMPL_WARN(
                "%s: the SO(2) weight of the state space (%g) is not the wheel radius (%g): path lengths will "
                "differ from lattice costs",
                getName().c_str(), space->getSubspaceWeight(1), world_->wheelRadius());
        if (!astar_ || &astar_->environment() != world_->lattice.get())
            astar_ = std::make_unique<search::AStar<search::SE2LatticeEnvironment>>(*world_->lattice);
    }

    void LatticeAStar::freeMemory()
    {
        DiscreteSearchPlanner::freeMemory();
        latticePath_.clear();
    }

    void LatticeAStar::clear()
    {
        DiscreteSearchPlanner::clear();
        generated_ = 0;
        heuristicTime_ = 0.0;
        fieldCells_ = 0;
        latticeCost_ = std::numeric_limits<double>::quiet_NaN();
    }

    bool LatticeAStar::findAnchor(const ob::State *state, bool fromState, LatticePose &pose, bool &exact,
                                  bool &anyValidPose) const
    {
        const LatticeFrame &frame = world_->frame;
        const auto &env = *world_->lattice;
        const LatticePose c = frame.nearestPose(state);
        struct Candidate
        {
            double distance;
            LatticePose pose;
        };
        std::vector<Candidate> candidates;
        ob::State *tmp = si_->allocState();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                for (int dh = -1; dh <= 1; ++dh)
                {
                    const LatticePose p{c.ix + dx, c.iy + dy, frame.wrapHeading(c.heading + dh)};
                    if (!env.inBounds(p.ix, p.iy))
                        continue;
                    frame.toState(p, tmp);
                    candidates.push_back({si_->distance(state, tmp), p});
                }
        std::stable_sort(candidates.begin(), candidates.end(),
                         [](const Candidate &a, const Candidate &b) { return a.distance < b.distance; });
        anyValidPose = false;
        exact = false;
        bool found = false;
        for (const auto &cand : candidates)
        {
            if (!env.poseValid(cand.pose.ix, cand.pose.iy, cand.pose.heading))
                continue;
            if (!anyValidPose)
            {
                anyValidPose = true;
                pose = cand.pose;  // the fallback target when nothing connects
            }
            if (cand.distance <= detail::SAME_STATE_DISTANCE)
            {
                pose = cand.pose;
                exact = true;
                found = true;
                break;
            }
            frame.toState(cand.pose, tmp);
            if (fromState ? si_->checkMotion(state, tmp) : si_->checkMotion(tmp, state))
            {
                pose = cand.pose;
                found = true;
                break;
            }
        }
        si_->freeState(tmp);
        return found;
    }

    ob::PlannerStatus LatticeAStar::solveImpl(const ob::PlannerTerminationCondition &ptc)
    {
        checkValidity();
        freeMemory();
        if (!astar_)
        {
            OMPL_ERROR("%s: not configured: %s", getName().c_str(), setupError_.c_str());
            return ob::PlannerStatus::CRASH;
        }
        const ob::State *start = nullptr, *target = nullptr;
        ob::PlannerStatus status;
        if (!findStartAndTarget(start, target, status))
            return status;

        const auto &env = *world_->lattice;
        const LatticeFrame &frame = world_->frame;
        LatticePose sp, gp;
        bool startExact = false, goalExact = false, anyValid = false;
        if (!findAnchor(start, true, sp, startExact, anyValid))
        {
            OMPL_ERROR(
                "%s: no valid lattice pose within one cell and one heading of the start is reachable by a "
                "valid motion",
                getName().c_str());
            return ob::PlannerStatus::INVALID_START;
        }
        const bool goalConnects = findAnchor(target, false, gp, goalExact, anyValid);
        if (!goalConnects && !anyValid)
        {
            OMPL_ERROR("%s: no valid lattice pose within one cell and one heading of the goal", getName().c_str());
            return ob::PlannerStatus::INVALID_GOAL;
        }
        if (!goalConnects)
            OMPL_WARN("%s: the goal cannot be reached from a nearby lattice pose: the solution will be approximate",
                      getName().c_str());
        if (ptc)
            return ob::PlannerStatus::TIMEOUT;

        const int startId = env.stateId(sp.ix, sp.iy, sp.heading);
        const int goalId = env.stateId(gp.ix, gp.iy, gp.heading);
        // Closest expanded pose to the target state: the end of an approximate solution. The SE(2)
        // distance (|dxy| + wheelRadius * |dyaw|) is evaluated here directly, per heading from a table:
        // a call through OMPL's state space per expansion would cost as much as the expansion itself.
        double tx, ty, tyaw;
        LatticeFrame::readSE2(target, tx, ty, tyaw);
        const double yawWeight = si_->getStateSpace()->as<ob::CompoundStateSpace>()->getSubspaceWeight(1);
        std::vector<double> turnDistance(static_cast<std::size_t>(env.numHeadings()));
        for (int k = 0; k < env.numHeadings(); ++k)
            turnDistance[k] = yawWeight * std::abs(LatticeFrame::normalizeYaw(frame.headingYaw(k) - tyaw));
        int best = startId;
        double bestDistance = std::numeric_limits<double>::infinity();
        std::size_t popped = 0;
        auto isGoal = [&](int s)
        {
            expansions_.store(++popped, std::memory_order_relaxed);
            if (s == goalId)
                return true;
            double x, y;
            frame.cellCenter(env.cellX(s), env.cellY(s), x, y);
            const double d = std::sqrt((x - tx) * (x - tx) + (y - ty) * (y - ty)) + turnDistance[env.heading(s)];
            if (d < bestDistance)
            {
                bestDistance = d;
                best = s;
            }
            return false;
        };
        LatticeQuery query{startId, goalId, gp, isGoal, &best, {}};
        query.options.weight = weight_;
        query.options.checkInterval = detail::CHECK_INTERVAL;
        query.options.stop = [&ptc] { return ptc(); };
        OMPL_DEBUG("%s: lattice search from (%d, %d, %d) to (%d, %d, %d), heuristic %s, weight %g", getName().c_str(),
                   sp.ix, sp.iy, sp.heading, gp.ix, gp.iy, gp.heading, getHeuristic().c_str(), weight_);
        const LatticeOutcome outcome = searchLattice(query);
        const search::SearchResult &result = outcome.result;
        expansions_ = result.stats.expansions;
        generated_ = result.stats.generated;

        const bool reached = result.found;
        const std::vector<int> &ids = outcome.ids;
        if (ids.empty())
            return result.stopped ? ob::PlannerStatus::TIMEOUT : ob::PlannerStatus::APPROXIMATE_SOLUTION;
        latticeCost_ = frame.toMetres(outcome.cost);

        // The path: exact start, lattice poses, exact goal (lattice end poses equal to the given
        // states are replaced by them, so the path starts and ends exactly where asked).
        for (const int s : ids)
            latticePath_.push_back({env.cellX(s), env.cellY(s), env.heading(s)});
        const bool appendGoal = reached && goalConnects;
        const auto path = anchoredPath(start, ids.size(), startExact, goalExact, target, appendGoal,
                                       [&](std::size_t i, ob::State *state) { frame.toState(latticePath_[i], state); });

        const bool approximate = addSolution(path, appendGoal);
        OMPL_INFORM(
            "%s: %s solution with %zu states, length %.4f m, %zu expansions (%.3f ms search, %.3f ms heuristic)",
            getName().c_str(), approximate ? "approximate" : "exact", path->getStateCount(), path->length(),
            result.stats.expansions, 1e3 * getSearchTime(), 1e3 * getHeuristicTime());
        return {true, approximate};
    }

    LatticeAStar::LatticeOutcome LatticeAStar::searchLattice(const LatticeQuery &q)
    {
        const auto t0 = std::chrono::steady_clock::now();
        // The 2D field grows inside the search, so its time is in the search time (heuristic time: the
        // setup, and the relaxation's move masks when a world's first query builds them).
        const search::SE2Heuristic h = lazyHeuristic(q, heuristic_);
        heuristicTime_ = detail::secondsSince(t0);
        LatticeOutcome out;
        const auto t1 = std::chrono::steady_clock::now();
        out.result = astar_->solve(q.startId, q.isGoal, h, q.options);
        searchTime_ = detail::secondsSince(t1);
        fieldCells_ = h.fieldExpansions();
        if (h.stopped() && !out.result.found)  // the time limit came while the 2D field grew (a huge map)
            return stoppedOutcome();
        out.ids = out.result.found ? out.result.path : astar_->pathTo(*q.nearest);
        if (!out.ids.empty())
            out.cost = astar_->cost(out.ids.back());
        return out;
    }

    search::SE2Heuristic LatticeAStar::lazyHeuristic(const LatticeQuery &q, search::SE2Heuristic::Kind kind) const
    {
        return search::SE2Heuristic(*world_->lattice, q.goal.ix, q.goal.iy, q.goal.heading, kind, q.options.stop,
                                    search::SE2Heuristic::Evaluation::Lazy, q.startId);
    }

    void LatticeAStar::getPlannerData(ob::PlannerData &data) const
    {
        DiscreteSearchPlanner::getPlannerData(data);
        data.properties["generated INTEGER"] = std::to_string(generated_);
        data.properties["field cells INTEGER"] = std::to_string(getFieldCells());
        const double cost = getLatticeCost();
        if (std::isfinite(cost))
            data.properties["lattice cost REAL"] = ompl::toString(cost);
    }
}  // namespace avin::planning
