#include "avin/ompl/avin_guided_search.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <ompl/util/Console.h>
#include <ompl/util/String.h>

#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/ompl/value_map_objective.h"
#include "planner_common.h"
#include "rollout_core.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    namespace
    {
        /** Mode repair: actions without getting closer after which the rollout hands over. */
        constexpr int REPAIR_STALL_STEPS = 16;
    }  // namespace

    AVINGuidedSearch::AVINGuidedSearch(const ob::SpaceInformationPtr &si, FootprintWorldPtr world)
      : LatticeAStar(si, std::move(world))
    {
        setName("AVINGuidedSearch");
        specs_.optimizingPaths = false;  // bounded-suboptimal
        // LatticeAStar's "weight" is replaced by "bound" (focal bound or wA* weight).
        params().remove("weight");
        declareParam<std::string>("mode", this, &AVINGuidedSearch::setMode, &AVINGuidedSearch::getMode,
                                  "focal,weighted,repair");
        declareParam<double>("bound", this, &AVINGuidedSearch::setBound, &AVINGuidedSearch::getBound, "1.:0.01:5.");
        declareParam<std::string>("guide", this, &AVINGuidedSearch::setGuide, &AVINGuidedSearch::getGuide, "avin,classical");
        declareParam<std::string>("model", this, &AVINGuidedSearch::setModel, &AVINGuidedSearch::getModel);
        declareParam<std::string>("calibration", this, &AVINGuidedSearch::setCalibration,
                                  &AVINGuidedSearch::getCalibration);
        declareParam<int>("network_calls", this, &AVINGuidedSearch::setNetworkCalls, &AVINGuidedSearch::getNetworkCalls,
                          "1:1:64");
        addPlannerProgressProperty("network calls INTEGER", [this] { return std::to_string(getNetworkCallsMade()); });
        addPlannerProgressProperty("inference time REAL", [this] { return ompl::toString(getInferenceTime()); });
        addPlannerProgressProperty("rollout steps INTEGER", [this] { return std::to_string(getRolloutSteps()); });
    }

    AVINGuidedSearch::~AVINGuidedSearch() = default;

    void AVINGuidedSearch::setMode(const std::string &mode)
    {
        if (mode == "focal")
            mode_ = Mode::Focal;
        else if (mode == "weighted")
            mode_ = Mode::Weighted;
        else if (mode == "repair")
            mode_ = Mode::Repair;
        else
            throw std::invalid_argument("AVINGuidedSearch: mode must be focal, weighted or repair, got \"" + mode +
                                        "\"");
        setup_ = false;  // repair mode loads another kind of model
    }

    std::string AVINGuidedSearch::getMode() const
    {
        switch (mode_)
        {
            case Mode::Focal:
                return "focal";
            case Mode::Weighted:
                return "weighted";
            case Mode::Repair:
                return "repair";
        }
        return "?";
    }

    void AVINGuidedSearch::setBound(double bound)
    {
        if (!std::isfinite(bound) || bound < 1.0)
            throw std::invalid_argument("AVINGuidedSearch: bound must be finite and >= 1, got " + ompl::toString(bound));
        bound_ = bound;
    }

    void AVINGuidedSearch::setGuide(const std::string &guide)
    {
        if (guide == "avin")
            avinGuide_ = true;
        else if (guide == "classical")
            avinGuide_ = false;
        else
            throw std::invalid_argument("AVINGuidedSearch: guide must be avin or classical, got \"" + guide + "\"");
    }

    std::string AVINGuidedSearch::getGuide() const
    {
        return avinGuide_ ? "avin" : "classical";
    }

    void AVINGuidedSearch::setModel(const std::string &path)
    {
        modelPath_ = path;
        setup_ = false;
    }

    void AVINGuidedSearch::setCalibration(const std::string &path)
    {
        calibrationPath_ = path;
        setup_ = false;
    }

    void AVINGuidedSearch::setNetworkCalls(int calls)
    {
        if (calls < 1 || calls > 4096)
            throw std::invalid_argument("AVINGuidedSearch: network_calls must be in 1..4096, got " + std::to_string(calls));
        networkCalls_ = calls;
    }

    void AVINGuidedSearch::setup()
    {
        LatticeAStar::setup();
        if (!astar_)
            return;  // LatticeAStar reported the problem
        if (!focal_ || &focal_->environment() != world_->lattice.get())
            focal_ = std::make_unique<search::FocalSearch<search::SE2LatticeEnvironment>>(*world_->lattice);
        if (!avinGuide_ && mode_ != Mode::Repair)
            return;
        // Not thrown from here (Benchmark calls setup() outside its try block): solve() reports CRASH.
        try
        {
            if (mode_ == Mode::Repair)
            {
                setupRepair();
                return;
            }
            if (modelPath_.empty())
                throw std::runtime_error("guide \"avin\" needs a model file (parameter model; or guide=classical)");
            const std::string calPath = calibrationPath_.empty() ? modelPath_ + ".calib.json" : calibrationPath_;
            if (!model_ || loadedModelPath_ != modelPath_)
            {
                model_ = std::make_shared<const learning::Model>(learning::Model::load(modelPath_));
                loadedModelPath_ = modelPath_;
                loadedCalibrationPath_.clear();
            }
            if (!calibration_ || loadedCalibrationPath_ != calPath)
            {
                auto cal = std::make_shared<learning::ValueCalibration>(learning::ValueCalibration::load(calPath));
                cal->checkModel(*model_, calPath);
                cal->checkModelFile(modelPath_, calPath);
                calibration_ = std::move(cal);
                loadedCalibrationPath_ = calPath;
            }
        }
        catch (const std::exception &e)
        {
            setupError_ = e.what();
            OMPL_ERROR("%s: %s", getName().c_str(), setupError_.c_str());
            model_.reset();
            loadedModelPath_.clear();
            calibration_.reset();
            astar_.reset();
        }
    }

    void AVINGuidedSearch::setupRepair()
    {
        // The rollout needs an AVIN-SE2 policy for this lattice's headings; no calibration.
        if (!model_ || loadedModelPath_ != modelPath_ || !model_->config().isSE2())
        {
            model_.reset();
            model_ = detail::loadRolloutModel(getName() + " (mode repair)", modelPath_, true);
            loadedModelPath_ = modelPath_;
            loadedCalibrationPath_.clear();
            calibration_.reset();
        }
        detail::checkLatticeModel(getName(), modelPath_, *model_, *world_->lattice, world_->frame.resolution());
    }

    void AVINGuidedSearch::clear()
    {
        LatticeAStar::clear();
        callsMade_ = 0;
        inferenceTime_ = 0.0;
        rolloutSteps_ = 0;
        rolloutSubgoalSteps_ = 0;
        rolloutOutcome_ = detail::rolloutStopName(detail::RolloutStop::None);
    }

    void AVINGuidedSearch::getPlannerData(ob::PlannerData &data) const
    {
        LatticeAStar::getPlannerData(data);
        data.properties["network calls INTEGER"] = std::to_string(getNetworkCallsMade());
        data.properties["inference time REAL"] = ompl::toString(getInferenceTime());
        if (mode_ == Mode::Repair)
        {
            data.properties["rollout steps INTEGER"] = std::to_string(getRolloutSteps());
            data.properties["rollout reached goal BOOLEAN"] =
                rolloutOutcome_ == detail::rolloutStopName(detail::RolloutStop::Goal) ? "1" : "0";
        }
    }

    LatticeAStar::LatticeOutcome AVINGuidedSearch::searchLattice(const LatticeQuery &q)
    {
        if (mode_ == Mode::Repair)
            return rolloutThenRepair(q);
        const auto &env = *world_->lattice;
        const auto t0 = std::chrono::steady_clock::now();
        const search::SE2Heuristic h = lazyHeuristic(q, heuristic_);
        // The guide: the AVIN value map over the any-heading-free cells, plus the turn cost to the
        // goal heading (octile_turn - octile, both closed-form).
        std::shared_ptr<const learning::ValueMap> valueMap;
        const search::SE2Heuristic octileTurn(env, q.goal.ix, q.goal.iy, q.goal.heading,
                                              search::SE2Heuristic::Kind::OctileTurn);
        const search::SE2Heuristic octile(env, q.goal.ix, q.goal.iy, q.goal.heading, search::SE2Heuristic::Kind::Octile);
        callsMade_ = 0;
        inferenceTime_ = 0.0;
        if (avinGuide_)
        {
            const LatticePose start{env.cellX(q.startId), env.cellY(q.startId), env.heading(q.startId)};
            valueMap = latticeValueMap(*model_, *calibration_, *world_, start, q.goal, networkCalls_);
            callsMade_ = static_cast<std::size_t>(valueMap->networkCalls());
            inferenceTime_ = valueMap->inferenceSeconds();
        }
        heuristicTime_ = detail::secondsSince(t0);
        const learning::ValueMap *vm = valueMap.get();
        auto guide = [&](int s) {
            if (vm == nullptr)
                return h(s);
            const double v = vm->costToGo(env.cellX(s), env.cellY(s));
            return std::isfinite(v) ? v + (octileTurn(s) - octile(s)) : search::INFINITE_COST;
        };

        LatticeOutcome out;
        const auto t1 = std::chrono::steady_clock::now();
        if (mode_ == Mode::Focal)
        {
            search::FocalOptions fo;
            fo.bound = bound_;
            fo.stop = q.options.stop;
            fo.checkInterval = q.options.checkInterval;
            out.result = focal_->solve(q.startId, q.isGoal, h, guide, fo);
            out.ids = out.result.found ? out.result.path : focal_->pathTo(*q.nearest);
            if (!out.ids.empty())
                out.cost = focal_->cost(out.ids.back());
        }
        else
        {
            search::SearchOptions so = q.options;
            so.weight = bound_;
            out.result = astar_->solve(q.startId, q.isGoal, guide, so);
            out.ids = out.result.found ? out.result.path : astar_->pathTo(*q.nearest);
            if (!out.ids.empty())
                out.cost = astar_->cost(out.ids.back());
        }
        searchTime_ = detail::secondsSince(t1);
        fieldCells_ = h.fieldExpansions();
        if (h.stopped() && !out.result.found)  // the time limit came while the anchor's field grew
            return stoppedOutcome();
        return out;
    }

    LatticeAStar::LatticeOutcome AVINGuidedSearch::rolloutThenRepair(const LatticeQuery &q)
    {
        const auto &env = *world_->lattice;
        callsMade_ = 0;
        inferenceTime_ = 0.0;
        rolloutSteps_ = 0;
        rolloutSubgoalSteps_ = 0;
        searchTime_ = 0.0;
        const auto t0 = std::chrono::steady_clock::now();
        // The focal search's anchor, and the rollout's measure of progress: dijkstra2d_turn whatever
        // the anchor (a weak anchor such as "zero" would make every rollout look stalled).
        const search::SE2Heuristic h = lazyHeuristic(q, heuristic_);
        std::unique_ptr<search::SE2Heuristic> strongest;
        if (heuristic_ != search::SE2Heuristic::Kind::Dijkstra2DTurn)
            strongest = std::make_unique<search::SE2Heuristic>(lazyHeuristic(q, search::SE2Heuristic::Kind::Dijkstra2DTurn));
        const search::SE2Heuristic &progressH = strongest ? *strongest : h;
        heuristicTime_ = detail::secondsSince(t0);

        // 1. The pure AVIN-SE2 policy from the start anchor. It stops after 2 x ceil(h(start)) + 16
        // actions (every action costs about a cell or more; the paper's success limit is twice the
        // optimal actions), or once 16 actions in a row have not lowered the least h seen: a policy
        // that has not arrived by then is repaired, rather than spending the planner's time on
        // network calls.
        const auto t1 = std::chrono::steady_clock::now();
        const double h0 = progressH(q.startId);
        const int maxSteps = std::min(detail::defaultMaxSteps(env.width(), env.height()),
                                      std::isfinite(h0) ? 2 * static_cast<int>(std::ceil(h0)) + 16 : 16);
        const auto progress = [&env, &progressH](const data::Pose &p) {
            return progressH(env.stateId(p.x, p.y, p.h));
        };
        double fieldSeconds = 0.0;
        const detail::RolloutTrace trace = detail::runLatticeRollout(
            *model_, env, world_->grid, q.startId, q.goal.ix, q.goal.iy, q.goal.heading, maxSteps, true,
            q.options.stop, detail::RolloutCounters{&rolloutSteps_, &callsMade_, &rolloutSubgoalSteps_, &inferenceTime_},
            fieldSeconds, progress, REPAIR_STALL_STEPS);
        rolloutOutcome_ = detail::rolloutStopName(trace.stop);
        heuristicTime_ = heuristicTime_ + fieldSeconds;  // the subgoals' cost-to-go field

        std::vector<int> prefix;
        std::vector<double> prefixCost{0.0};  // cost from the start to prefix[i], in cells
        for (std::size_t i = 0; i < trace.poses.size(); ++i)
        {
            prefix.push_back(env.stateId(trace.poses[i].x, trace.poses[i].y, trace.poses[i].h));
            if (i > 0)
                prefixCost.push_back(prefixCost.back() +
                                     env.geometry().motions()[static_cast<std::size_t>(trace.actions[i - 1])].cost);
        }
        LatticeOutcome out;
        if (trace.stop == detail::RolloutStop::Goal)
        {
            out.result.found = true;
            out.ids = prefix;
            out.cost = prefixCost.back();
            searchTime_ = detail::secondsSince(t1) - fieldSeconds;
            return out;
        }

        // The visited pose nearest to the goal by h (its first visit: the prefix up to it has no cycle).
        std::size_t k = 0;
        for (std::size_t i = 1; i < prefix.size(); ++i)
            if (progressH(prefix[i]) < progressH(prefix[k]))
                k = i;
        auto prefixUpTo = [&](std::size_t n) {
            out.ids.assign(prefix.begin(), prefix.begin() + static_cast<std::ptrdiff_t>(n) + 1);
            out.cost = prefixCost[n];
        };
        if (trace.stop == detail::RolloutStop::Terminated)
        {
            // No time left for a search: the rollout up to its best pose is the approximate answer.
            prefixUpTo(k);
            out.result.stopped = true;
            searchTime_ = detail::secondsSince(t1) - fieldSeconds;
            return out;
        }

        // 2. Repair: a focal search (classical guide, the same bound) from that pose. If the goal is
        // unreachable from there, search again from the start anchor, so the planner is complete
        // whatever the rollout did (the lattice's motions need not be reversible for this).
        search::FocalOptions fo;
        fo.bound = bound_;
        fo.stop = q.options.stop;
        fo.checkInterval = q.options.checkInterval;
        auto classical = [&h](int s) { return h(s); };
        std::size_t expansions = 0, generated = 0;
        // A search's outcome spliced onto the prefix: where its path passes a pose of prefix[0..from],
        // continue from that pose's first visit (drops the detour in between).
        auto splice = [&](std::size_t from, const std::vector<int> &tail) {
            std::size_t cut = from, tailFrom = 0;
            for (std::size_t t = tail.size(); t-- > 0;)
            {
                const auto end = prefix.begin() + static_cast<std::ptrdiff_t>(from) + 1;
                const auto it = std::find(prefix.begin(), end, tail[t]);
                if (it != end)
                {
                    cut = static_cast<std::size_t>(it - prefix.begin());
                    tailFrom = t;
                    break;
                }
            }
            out.ids.assign(prefix.begin(), prefix.begin() + static_cast<std::ptrdiff_t>(cut));
            out.ids.insert(out.ids.end(), tail.begin() + static_cast<std::ptrdiff_t>(tailFrom), tail.end());
            out.cost = prefixCost[cut] + (focal_->cost(tail.back()) - focal_->cost(tail[tailFrom]));
        };
        auto attempt = [&](std::size_t from) {
            out.result = focal_->solve(prefix[from], q.isGoal, h, classical, fo);
            expansions += out.result.stats.expansions;
            generated += out.result.stats.generated;
            const std::vector<int> tail = out.result.found ? out.result.path : focal_->pathTo(*q.nearest);
            if (tail.empty())
                prefixUpTo(from);  // nothing expanded nearer than where the search began
            else
                splice(from, tail);
            return out.result.found;
        };
        bool found = attempt(k);
        if (!found && !out.result.stopped && k != 0)
        {
            // Keep the first answer if the rerun from the start is stopped before it finds one.
            const LatticeOutcome first = out;
            found = attempt(0);
            if (!found && out.result.stopped)
            {
                out = first;
                out.result.stopped = true;
            }
        }
        searchTime_ = detail::secondsSince(t1) - fieldSeconds;
        out.result.stats.expansions = expansions;
        out.result.stats.generated = generated;
        out.result.found = found;
        return out;
    }
}  // namespace avin::planning
