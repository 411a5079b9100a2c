#include "avin/ompl/avin_guided_search.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <ompl/util/Console.h>
#include <ompl/util/String.h>

#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/ompl/value_map_objective.h"
#include "planner_common.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    AVINGuidedSearch::AVINGuidedSearch(const ob::SpaceInformationPtr &si, FootprintWorldPtr world)
      : LatticeAStar(si, std::move(world))
    {
        setName("AVINGuidedSearch");
        specs_.optimizingPaths = false;  // bounded-suboptimal
        // LatticeAStar's "weight" is replaced by "bound" (focal bound or wA* weight).
        params().remove("weight");
        declareParam<std::string>("mode", this, &AVINGuidedSearch::setMode, &AVINGuidedSearch::getMode, "focal,weighted");
        declareParam<double>("bound", this, &AVINGuidedSearch::setBound, &AVINGuidedSearch::getBound, "1.:0.01:5.");
        declareParam<std::string>("guide", this, &AVINGuidedSearch::setGuide, &AVINGuidedSearch::getGuide, "avin,classical");
        declareParam<std::string>("model", this, &AVINGuidedSearch::setModel, &AVINGuidedSearch::getModel);
        declareParam<std::string>("calibration", this, &AVINGuidedSearch::setCalibration,
                                  &AVINGuidedSearch::getCalibration);
        declareParam<int>("network_calls", this, &AVINGuidedSearch::setNetworkCalls, &AVINGuidedSearch::getNetworkCalls,
                          "1:1:64");
        addPlannerProgressProperty("network calls INTEGER", [this] { return std::to_string(getNetworkCallsMade()); });
        addPlannerProgressProperty("inference time REAL", [this] { return ompl::toString(getInferenceTime()); });
    }

    AVINGuidedSearch::~AVINGuidedSearch() = default;

    void AVINGuidedSearch::setMode(const std::string &mode)
    {
        if (mode == "focal")
            mode_ = Mode::Focal;
        else if (mode == "weighted")
            mode_ = Mode::Weighted;
        else
            throw std::invalid_argument("AVINGuidedSearch: mode must be focal or weighted, got \"" + mode + "\"");
    }

    std::string AVINGuidedSearch::getMode() const
    {
        return mode_ == Mode::Focal ? "focal" : "weighted";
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
        if (!avinGuide_)
            return;
        // Not thrown from here (Benchmark calls setup() outside its try block): solve() reports CRASH.
        try
        {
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
            calibration_.reset();
            astar_.reset();
        }
    }

    void AVINGuidedSearch::clear()
    {
        LatticeAStar::clear();
        callsMade_ = 0;
        inferenceTime_ = 0.0;
    }

    void AVINGuidedSearch::getPlannerData(ob::PlannerData &data) const
    {
        LatticeAStar::getPlannerData(data);
        data.properties["network calls INTEGER"] = std::to_string(callsMade_);
        data.properties["inference time REAL"] = ompl::toString(inferenceTime_);
    }

    LatticeAStar::LatticeOutcome AVINGuidedSearch::searchLattice(const LatticeQuery &q)
    {
        const auto &env = *world_->lattice;
        const auto t0 = std::chrono::steady_clock::now();
        const search::SE2Heuristic h(env, q.goal.ix, q.goal.iy, q.goal.heading, heuristic_);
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
        return out;
    }
}  // namespace avin::planning
