#include "avin/ompl/planner_registry.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <dlfcn.h>
#include <limits>
#include <set>

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/samplers/BridgeTestValidStateSampler.h>
#include <ompl/base/samplers/GaussianValidStateSampler.h>
#include <ompl/base/samplers/MaximizeClearanceValidStateSampler.h>
#include <ompl/base/samplers/ObstacleBasedValidStateSampler.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/geometric/planners/AnytimePathShortening.h>
#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/est/ProjEST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/prm/SPARS.h>
#include <ompl/geometric/planners/prm/SPARStwo.h>
#include <ompl/geometric/planners/rlrt/BiRLRT.h>
#include <ompl/geometric/planners/rlrt/RLRT.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyLBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/sst/SST.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/String.h>

#include "avin/grid/error.h"
#include "avin/ompl/benchmark_config.h"
#include "avin/ompl/grid2d_astar.h"
#include "avin/ompl/avin_guided_search.h"
#include "avin/ompl/avin_rollout.h"
#include "avin/ompl/grid2d_avin_rollout.h"
#include "avin/ompl/lattice_astar.h"
#include "avin/ompl/plugin.h"

namespace avin::planning
{
    namespace ob = ompl::base;
    namespace og = ompl::geometric;

    namespace
    {
        std::string join(const std::vector<std::string> &v)
        {
            std::string s;
            for (const auto &k : v)
                s += (s.empty() ? "" : ", ") + k;
            return s;
        }
        std::string lower(std::string s)
        {
            std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            return s;
        }
        std::string trim(const std::string &s)
        {
            const auto b = s.find_first_not_of(" \t\r\n");
            if (b == std::string::npos)
                return "";
            return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
        }
        [[noreturn]] void fail(const std::string &source, int line, const std::string &what)
        {
            if (source.empty())
                throw InputError(what);
            throw InputError(source, line > 0 ? "line " + std::to_string(line) : "", what);
        }

        template <class T>
        bool is(const ob::GenericParam &p)
        {
            return dynamic_cast<const ob::SpecificParam<T> *>(&p) != nullptr;
        }

        std::string checkSigned(const std::string &v, long long lo, long long hi)
        {
            errno = 0;
            char *end = nullptr;
            const long long n = std::strtoll(v.c_str(), &end, 10);
            if (v.empty() || end != v.c_str() + v.size() || std::isspace(static_cast<unsigned char>(v[0])))
                return "'" + v + "' is not an integer";
            if (errno == ERANGE || n < lo || n > hi)
                return "'" + v + "' is outside " + std::to_string(lo) + ".." + std::to_string(hi);
            return "";
        }
        std::string checkUnsigned(const std::string &v, unsigned long long hi)
        {
            if (v.empty() || !std::isdigit(static_cast<unsigned char>(v[0])))
                return "'" + v + "' is not a non-negative integer";
            errno = 0;
            char *end = nullptr;
            const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
            if (end != v.c_str() + v.size())
                return "'" + v + "' is not a non-negative integer";
            if (errno == ERANGE || n > hi)
                return "'" + v + "' is outside 0.." + std::to_string(hi);
            return "";
        }
        std::string checkReal(const std::string &v)
        {
            errno = 0;
            char *end = nullptr;
            if (v.empty() || std::isspace(static_cast<unsigned char>(v[0])))
                return "'" + v + "' is not a number";
            const double d = std::strtod(v.c_str(), &end);
            if (end != v.c_str() + v.size())
                return "'" + v + "' is not a number";
            if (errno == ERANGE || !std::isfinite(d))
                return "'" + v + "' is not a finite number";
            return "";
        }

        /** Sets @p param to @p value strictly; "" on success, else why not. */
        std::string setStrict(ob::GenericParam &param, const std::string &value)
        {
            const std::string why = checkParameterValue(param, value);
            if (!why.empty())
                return why;
            std::string v = value;
            if (is<bool>(param))
                v = (lower(value) == "true" || value == "1") ? "1" : "0";
            try
            {
                if (!param.setValue(v))
                    return "'" + value + "' was rejected";
            }
            catch (const std::exception &e)  // ompl::Exception (a std::runtime_error), std::invalid_argument, ...
            {
                return "'" + value + "' was rejected: " + e.what();
            }
            return "";
        }

        std::string rangeHint(const ob::GenericParam &param)
        {
            return param.getRangeSuggestion().empty() ? "" : " (suggested range: " + param.getRangeSuggestion() + ")";
        }

        ob::ValidStateSamplerAllocator samplerAllocator(const std::string &name)
        {
            if (name == "uniform")
                return [](const ob::SpaceInformation *si) { return std::make_shared<ob::UniformValidStateSampler>(si); };
            if (name == "gaussian")
                return [](const ob::SpaceInformation *si) { return std::make_shared<ob::GaussianValidStateSampler>(si); };
            if (name == "obstacle_based")
                return [](const ob::SpaceInformation *si) {
                    return std::make_shared<ob::ObstacleBasedValidStateSampler>(si);
                };
            if (name == "max_clearance")
                return [](const ob::SpaceInformation *si) {
                    return std::make_shared<ob::MaximizeClearanceValidStateSampler>(si);
                };
            if (name == "bridge_test")
                return [](const ob::SpaceInformation *si) {
                    return std::make_shared<ob::BridgeTestValidStateSampler>(si);
                };
            return nullptr;
        }
        const char *SAMPLERS = "uniform, gaussian, obstacle_based, max_clearance, bridge_test";

        /** BIT* / ABIT* without the two progress properties that are not thread-safe in OMPL 1.5.2:
         *  "current free states" and "current graph vertices" list BIT*'s nearest-neighbour
         *  structures (NearestNeighborsGNATNoThreadSafety::list) from ompl::tools::Benchmark's
         *  progress thread while solve() prunes them, which corrupts the heap (seen here as
         *  "corrupted size vs. prev_size" / SIGSEGV in a 3 s benchmark run). The other progress
         *  properties (best cost, iterations, collision checks, ...) only read counters. */
        template <class P>
        class ProgressSafeBIT : public P
        {
        public:
            explicit ProgressSafeBIT(const ob::SpaceInformationPtr &si) : P(si)
            {
                this->plannerProgressProperties_.erase("current free states INTEGER");
                this->plannerProgressProperties_.erase("current graph vertices INTEGER");
            }
        };
    }  // namespace

    // ---------------------------------------------------------------------------------------------
    // PlannerRegistry

    std::string PlannerRegistry::checkKey(const std::string &key)
    {
        if (key.empty())
            return "a planner key must not be empty";
        if (!std::islower(static_cast<unsigned char>(key[0])))
            return "planner key '" + key + "' must start with a lowercase letter";
        for (unsigned char c : key)
            if (!(std::islower(c) || std::isdigit(c) || c == '_'))
                return "planner key '" + key + "' may only hold lowercase letters, digits and '_' (cfg keys are lower-cased)";
        if (key == "problem")
            return "'problem' is reserved (problem.<param> lines in [planner])";
        return "";
    }

    void PlannerRegistry::add(const std::string &key, const std::string &description, ob::PlannerAllocator allocator)
    {
        add(key, description, std::move(allocator), "");
    }

    void PlannerRegistry::add(const std::string &key, const std::string &description, ob::PlannerAllocator allocator,
                              const std::string &origin)
    {
        const std::string why = checkKey(key);
        if (!why.empty())
            throw InputError("PlannerRegistry: " + why);
        if (!allocator)
            throw InputError("PlannerRegistry: planner '" + key + "' has no allocator");
        const auto it = entries_.find(key);
        if (it != entries_.end())
            throw InputError("PlannerRegistry: planner '" + key + "' is already registered" +
                             (it->second.origin.empty() ? "" : " (by " + it->second.origin + ")") +
                             (origin.empty() ? "" : "; " + origin + " registers it again"));
        entries_[key] = PlannerRegistryEntry{key, description, std::move(allocator), origin};
    }

    bool PlannerRegistry::contains(const std::string &key) const
    {
        return entries_.count(key) != 0;
    }

    std::vector<std::string> PlannerRegistry::keys() const
    {
        std::vector<std::string> k;
        k.reserve(entries_.size());
        for (const auto &e : entries_)
            k.push_back(e.first);
        return k;
    }

    const PlannerRegistryEntry &PlannerRegistry::entry(const std::string &key) const
    {
        const auto it = entries_.find(key);
        if (it == entries_.end())
            throw InputError("unknown planner '" + key + "' (known: " + join(keys()) + ")");
        return it->second;
    }

    ob::PlannerPtr PlannerRegistry::allocate(const std::string &key, const ob::SpaceInformationPtr &si) const
    {
        const PlannerRegistryEntry &e = entry(key);
        ob::PlannerPtr p;
        try
        {
            p = e.allocator(si);
        }
        catch (const std::exception &ex)
        {
            throw Error("planner '" + key + "': allocation failed: " + ex.what());
        }
        if (!p)
            throw Error("planner '" + key + "': the allocator returned no planner");
        return p;
    }

    namespace
    {
        /** Adds to a PlannerRegistry with an origin label. */
        class OriginRegistrar final : public PlannerRegistrar
        {
        public:
            OriginRegistrar(PlannerRegistry &r, std::string origin) : r_(r), origin_(std::move(origin))
            {
            }
            using PlannerRegistrar::add;
            void add(const std::string &key, const std::string &description, ob::PlannerAllocator allocator) override
            {
                r_.add(key, description, std::move(allocator), origin_);
            }

        private:
            PlannerRegistry &r_;
            std::string origin_;
        };
    }  // namespace

    PlannerRegistry PlannerRegistry::withOmplPlanners()
    {
        PlannerRegistry r;
        OriginRegistrar o(r, "OMPL");
        registerOmplPlanners(o);
        return r;
    }

    PlannerRegistry PlannerRegistry::withDefaults()
    {
        PlannerRegistry r = withOmplPlanners();
        OriginRegistrar a(r, BUILTIN_ORIGIN);
        registerLibraryPlanners(a);
        return r;
    }

    void registerOmplPlanners(PlannerRegistrar &r)
    {
        // OMPL.app's ompl_benchmark names (CFGBenchmark), and the 1.5.2 planners it lacks
        // (informedrrtstar, sorrtstar, rrtsharp, bitrrt, rlrt, birlrt). Not registered: planners that
        // need extra inputs (XXL: a decomposition, VFRRT: a vector field, TSRRT: a task space,
        // QRRT: a quotient-space hierarchy, Lightning/Thunder: an experience database) and the
        // parallel variants pRRT / pSBL.
        r.add<og::RRTConnect>("rrtconnect", "OMPL RRTConnect: bidirectional RRT (fast, not optimizing)");
        r.add<og::RRT>("rrt", "OMPL RRT: rapidly-exploring random tree");
        r.add<og::LazyRRT>("lazyrrt", "OMPL LazyRRT: RRT with lazy collision checking");
        r.add<og::RRTstar>("rrtstar", "OMPL RRT*: asymptotically optimal RRT");
        r.add<og::InformedRRTstar>("informedrrtstar", "OMPL Informed RRT*: RRT* with informed sampling");
        r.add<og::SORRTstar>("sorrtstar", "OMPL SORRT*: sorted informed RRT*");
        r.add<og::RRTsharp>("rrtsharp", "OMPL RRT#: asymptotically optimal, rewiring by a cost-to-come queue");
        r.add<og::RRTXstatic>("rrtxstatic", "OMPL RRTX (static): asymptotically optimal with epsilon-consistency");
        r.add<og::TRRT>("trrt", "OMPL T-RRT: transition-based RRT (cost maps)");
        r.add<og::BiTRRT>("bitrrt", "OMPL BiT-RRT: bidirectional T-RRT");
        r.add<og::LBTRRT>("lbtrrt", "OMPL LBT-RRT: lower-bound tree RRT (asymptotically near-optimal)");
        r.add<og::LazyLBTRRT>("lazylbtrrt", "OMPL Lazy LBT-RRT");
        r.add<ProgressSafeBIT<og::BITstar>>("bitstar", "OMPL BIT*: batch informed trees (asymptotically optimal)");
        r.add<ProgressSafeBIT<og::ABITstar>>("abitstar", "OMPL ABIT*: advanced BIT* (inflated, truncated search)");
        r.add<og::AITstar>("aitstar", "OMPL AIT*: adaptively informed trees");
        r.add<og::FMT>("fmt", "OMPL FMT*: fast marching tree");
        r.add<og::BFMT>("bfmt", "OMPL BFMT*: bidirectional FMT*");
        r.add<og::PRM>("prm", "OMPL PRM: probabilistic roadmap");
        r.add<og::PRMstar>("prmstar", "OMPL PRM*: asymptotically optimal PRM");
        r.add<og::LazyPRM>("lazyprm", "OMPL LazyPRM: PRM with lazy collision checking");
        r.add<og::LazyPRMstar>("lazyprmstar", "OMPL LazyPRM*");
        r.add<og::SPARS>("spars", "OMPL SPARS: sparse roadmap spanner");
        r.add<og::SPARStwo>("spars2", "OMPL SPARS2: sparse roadmap spanner, version 2");
        r.add<og::KPIECE1>("kpiece", "OMPL KPIECE1: projection-based exploration");
        r.add<og::BKPIECE1>("bkpiece", "OMPL BKPIECE1: bidirectional KPIECE");
        r.add<og::LBKPIECE1>("lbkpiece", "OMPL LBKPIECE1: lazy bidirectional KPIECE");
        r.add<og::EST>("est", "OMPL EST: expansive space trees");
        r.add<og::BiEST>("biest", "OMPL BiEST: bidirectional EST");
        r.add<og::ProjEST>("projest", "OMPL ProjEST: EST on a projection");
        r.add<og::SBL>("sbl", "OMPL SBL: single-query bidirectional lazy planner");
        r.add<og::STRIDE>("stride", "OMPL STRIDE: search tree with resolution-independent density estimation");
        r.add<og::PDST>("pdst", "OMPL PDST: path-directed subdivision tree");
        r.add<og::SST>("sst", "OMPL SST: stable sparse RRT (asymptotically near-optimal)");
        r.add<og::RLRT>("rlrt", "OMPL RLRT: range-limited random tree");
        r.add<og::BiRLRT>("birlrt", "OMPL BiRLRT: bidirectional RLRT");
        r.add<og::AnytimePathShortening>("anytimepathshortening",
                                         "OMPL AnytimePathShortening: parallel planners + path hybridization");
        r.add<og::CForest>("cforest", "OMPL CForest: coupled forest of RRT* trees (multithreaded)");
    }

    void registerLibraryPlanners(PlannerRegistrar &r)
    {
        r.add<LatticeAStar>("latticeastar", "AVIN-OMPL LatticeAStar: A* on the SE(2) footprint lattice (optimal on the lattice)");
        r.add<Grid2DAStar>("grid2dastar", "AVIN-OMPL Grid2DAStar: 8-connected A* on the 2D grid (realvector2 problems)");
        r.add<AVINGuidedSearch>("avinguided",
                                "AVIN-OMPL AVINGuidedSearch: focal / weighted search on the SE(2) lattice guided by an AVIN "
                                "value map, or an AVIN-SE2 rollout repaired by search (complete; focal: cost <= "
                                "bound x optimal)");
        r.add<AVINRollout>("avinrollout",
                           "AVIN-OMPL AVINRollout: the pure AVIN-SE2 policy on the SE(2) lattice (re-inference per step, "
                           "subgoals beyond the window; needs parameter model)");
        r.add<Grid2DAVINRollout>("grid2davinrollout",
                                 "AVIN-OMPL Grid2DAVINRollout: AVIN-2D/VIN/HVIN policy rollout on the 2D grid (realvector2 "
                                 "problems; subgoals beyond the window; needs parameter model)");
    }

    // ---------------------------------------------------------------------------------------------
    // Planner parameters

    std::vector<std::string> plannerParameterNames(const ob::Planner &planner)
    {
        std::vector<std::string> names;
        planner.params().getParamNames(names);
        std::sort(names.begin(), names.end());
        return names;
    }

    std::string checkParameterValue(const ob::GenericParam &p, const std::string &value)
    {
        const std::string v = value;
        if (is<bool>(p))
        {
            const std::string l = lower(v);
            if (l == "0" || l == "1" || l == "true" || l == "false")
                return "";
            return "'" + v + "' is not a boolean (0, 1, true, false)";
        }
        if (is<int>(p))
            return checkSigned(v, INT_MIN, INT_MAX);
        if (is<long>(p))
            return checkSigned(v, LONG_MIN, LONG_MAX);
        if (is<long long>(p))
            return checkSigned(v, LLONG_MIN, LLONG_MAX);
        if (is<unsigned int>(p))
            return checkUnsigned(v, UINT_MAX);
        if (is<unsigned long>(p))
            return checkUnsigned(v, ULONG_MAX);
        if (is<unsigned long long>(p))
            return checkUnsigned(v, ULLONG_MAX);
        if (is<float>(p) || is<double>(p) || is<long double>(p))
            return checkReal(v);
        if (is<char>(p))
            return v.size() == 1 ? "" : "'" + v + "' is not a single character";
        return "";  // std::string or another type: the setter decides
    }

    void setPlannerParameter(ob::Planner &planner, const std::string &name, const std::string &value,
                             const std::string &source, int line)
    {
        const std::string label = "planner " + planner.getName();
        if (!planner.params().hasParam(name))
        {
            const auto names = plannerParameterNames(planner);
            fail(source, line,
                 label + " has no parameter '" + name + "' (its parameters: " + (names.empty() ? "none" : join(names)) +
                     "; the instance name is set with <planner>.name)");
        }
        ob::GenericParam &param = *planner.params().getParam(name);
        const std::string why = setStrict(param, trim(value));
        if (!why.empty())
            fail(source, line, label + " parameter '" + name + "': " + why + rangeHint(param));
    }

    ob::PlannerPtr configurePlanner(const PlannerRegistry &registry, const PlannerConfig &config,
                                    const ob::SpaceInformationPtr &si, const std::string &source)
    {
        ob::PlannerPtr planner;
        try
        {
            planner = registry.allocate(config.key, si);
        }
        catch (const std::exception &e)
        {
            fail(source, config.line, e.what());
        }
        if (!config.name.empty())
            planner->setName(config.name);
        for (const auto &kv : config.params)
            setPlannerParameter(*planner, kv.first, kv.second.value, source, kv.second.line);
        return planner;
    }

    // ---------------------------------------------------------------------------------------------
    // problem.* parameters

    ProblemParameters::ProblemParameters(ob::SpaceInformationPtr si, ob::OptimizationObjectivePtr objective)
      : si_(std::move(si)), objective_(std::move(objective))
    {
        if (!si_)
            throw Error("ProblemParameters: no SpaceInformation");
        if (!si_->isSetup())
            si_->setup();
    }

    std::vector<std::string> ProblemParameters::names() const
    {
        std::vector<std::string> n;
        si_->params().getParamNames(n);
        n.push_back("sampler");
        if (objective_)
            n.push_back("objective.threshold");
        std::sort(n.begin(), n.end());
        return n;
    }

    void ProblemParameters::resetup()
    {
        // OMPL 1.5.2: StateSpace::setup() recomputes the longest valid segment from the fraction and
        // SpaceInformation::setup() re-collects the state space's (and projections') parameters.
        si_->setup();
    }

    void ProblemParameters::set(const std::string &name, const std::string &rawValue, const std::string &source, int line)
    {
        const std::string value = trim(rawValue);
        if (name == "sampler")
        {
            auto alloc = samplerAllocator(lower(value));
            if (!alloc)
                fail(source, line, "problem.sampler: '" + value + "' is not a valid state sampler (known: " + SAMPLERS + ")");
            si_->setValidStateSamplerAllocator(alloc);
            sampler_ = lower(value);
            return;
        }
        if (name == "objective.threshold" && objective_)
        {
            const std::string why = checkReal(value);
            if (!why.empty())
                fail(source, line, "problem.objective.threshold: " + why);
            objective_->setCostThreshold(ob::Cost(std::strtod(value.c_str(), nullptr)));
            return;
        }
        if (!si_->params().hasParam(name))
            fail(source, line,
                 "problem." + name + ": not a parameter of this problem's SpaceInformation or state space (known: " +
                     join(names()) + ")");
        ob::GenericParam &param = *si_->params().getParam(name);
        const std::string why = setStrict(param, value);
        if (!why.empty())
            fail(source, line, "problem." + name + ": " + why + rangeHint(param));
        resetup();
    }

    ProblemParameters::Snapshot ProblemParameters::save() const
    {
        Snapshot s;
        const auto &space = si_->getStateSpace();
        s.longestValidSegmentFraction = space->getLongestValidSegmentFraction();
        s.validSegmentCountFactor = space->getValidSegmentCountFactor();
        if (space->hasDefaultProjection())
            s.cellSizes = space->getDefaultProjection()->getCellSizes();
        s.sampler = sampler_;
        if (objective_)
            s.objectiveThreshold = objective_->getCostThreshold().value();
        std::map<std::string, std::string> all;
        si_->params().getParams(all);
        for (const auto &kv : all)
            if (kv.first != "longest_valid_segment_fraction" && kv.first != "valid_segment_count_factor" &&
                kv.first.rfind("projection.", 0) != 0)
                s.other.insert(kv);
        return s;
    }

    void ProblemParameters::restore(const Snapshot &s)
    {
        const auto &space = si_->getStateSpace();
        bool changed = false;
        if (space->getLongestValidSegmentFraction() != s.longestValidSegmentFraction)
        {
            space->setLongestValidSegmentFraction(s.longestValidSegmentFraction);
            changed = true;
        }
        if (space->getValidSegmentCountFactor() != s.validSegmentCountFactor)
        {
            space->setValidSegmentCountFactor(s.validSegmentCountFactor);
            changed = true;
        }
        if (space->hasDefaultProjection() && !s.cellSizes.empty() &&
            space->getDefaultProjection()->getCellSizes() != s.cellSizes)
        {
            space->getDefaultProjection()->setCellSizes(s.cellSizes);
            changed = true;
        }
        std::map<std::string, std::string> all;
        si_->params().getParams(all);
        for (const auto &kv : s.other)
        {
            const auto it = all.find(kv.first);
            if (it != all.end() && it->second != kv.second)
            {
                si_->params().setParam(kv.first, kv.second);
                changed = true;
            }
        }
        if (sampler_ != s.sampler)
        {
            if (s.sampler.empty())
                si_->clearValidStateSamplerAllocator();
            else
                si_->setValidStateSamplerAllocator(samplerAllocator(s.sampler));
            sampler_ = s.sampler;
        }
        if (objective_)
            objective_->setCostThreshold(ob::Cost(s.objectiveThreshold));
        if (changed)
            resetup();
    }

    // ---------------------------------------------------------------------------------------------
    // Plugins

    namespace
    {
        /** Collects a plugin's registrations; committed only when all of them are valid. */
        class StagingRegistrar final : public PlannerRegistrar
        {
        public:
            using PlannerRegistrar::add;
            void add(const std::string &key, const std::string &description, ob::PlannerAllocator allocator) override
            {
                const std::string why = PlannerRegistry::checkKey(key);
                if (!why.empty())
                    throw InputError(why);
                if (!allocator)
                    throw InputError("planner '" + key + "' has no allocator");
                for (const auto &e : entries)
                    if (e.key == key)
                        throw InputError("planner '" + key + "' registered twice");
                entries.push_back(PlannerRegistryEntry{key, description, std::move(allocator), ""});
            }
            std::vector<PlannerRegistryEntry> entries;
        };

        std::string omplVersionString(std::uint32_t v)
        {
            return std::to_string(v / 1000000) + "." + std::to_string(v / 1000 % 1000) + "." + std::to_string(v % 1000);
        }
    }  // namespace

    PluginInfo loadPlannerPlugin(const std::string &path, PlannerRegistry &registry)
    {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (path.empty())
            throw InputError("planner plugin: empty file name");
        if (!fs::exists(path, ec))
            throw InputError(path, "", "planner plugin: no such file");
        if (!fs::is_regular_file(path, ec))
            throw InputError(path, "", "planner plugin: not a regular file");
        const std::string canonical = fs::canonical(path, ec).string();
        const std::string file = ec ? path : canonical;

        PluginInfo info;
        info.path = file;
        const auto &loaded = registry.pluginFiles();
        if (std::find(loaded.begin(), loaded.end(), file) != loaded.end())
        {
            for (const auto &e : registry.entries())
                if (e.second.origin == "plugin " + file)
                    info.keys.push_back(e.first);
            return info;
        }

        dlerror();
        // RTLD_NOW: unresolved symbols fail here, not in the middle of a benchmark. RTLD_NODELETE:
        // never unmapped, since planners allocated from it hold vtables and code in it.
        void *handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
        if (handle == nullptr)
        {
            const char *err = dlerror();
            throw InputError(file, "", std::string("planner plugin: cannot load the library: ") + (err ? err : "unknown error"));
        }
        dlerror();
        void *symbol = dlsym(handle, AVIN_PLANNER_PLUGIN_SYMBOL);
        if (symbol == nullptr)
            throw InputError(file, "",
                             "planner plugin: the library does not export '" AVIN_PLANNER_PLUGIN_SYMBOL
                             "' (not an AVIN planner plugin: define its entry point with AVIN_PLANNER_PLUGIN(...) "
                             "from avin/ompl/plugin.h)");
        AvinPlannerPluginEntry entry = nullptr;
        static_assert(sizeof(entry) == sizeof(symbol), "function and object pointers differ in size");
        std::memcpy(&entry, &symbol, sizeof entry);
        const AvinPlannerPluginInfo *pi = entry();
        if (pi == nullptr)
            throw InputError(file, "", "planner plugin: " AVIN_PLANNER_PLUGIN_SYMBOL "() returned no plugin description");
        // The handshake: these two fields come first in every ABI version.
        if (pi->abiVersion != AVIN_PLUGIN_ABI_VERSION)
            throw InputError(file, "",
                             "planner plugin: built for AVIN plugin ABI " + std::to_string(pi->abiVersion) +
                                 ", but this program speaks ABI " + std::to_string(AVIN_PLUGIN_ABI_VERSION) +
                                 ": rebuild the plugin against this AVIN-OMPL (include/avin/ompl/plugin.h)");
        if (pi->omplVersionValue != OMPL_VERSION_VALUE)
            throw InputError(file, "",
                             "planner plugin: built against OMPL " + omplVersionString(pi->omplVersionValue) +
                                 " (OMPL_VERSION_VALUE " + std::to_string(pi->omplVersionValue) +
                                 "), but this program uses OMPL " + omplVersionString(OMPL_VERSION_VALUE) + " (" +
                                 std::to_string(OMPL_VERSION_VALUE) + "): rebuild the plugin against this OMPL");
        info.name = pi->name != nullptr ? pi->name : "";
        info.version = pi->version != nullptr ? pi->version : "";
        if (pi->registerPlanners == nullptr)
            throw InputError(file, "", "planner plugin '" + info.name + "': no registration function");

        StagingRegistrar staging;
        try
        {
            pi->registerPlanners(staging);
        }
        catch (const std::exception &e)
        {
            throw InputError(file, "", "planner plugin '" + info.name + "': registration failed: " + e.what());
        }
        catch (...)
        {
            throw InputError(file, "", "planner plugin '" + info.name + "': registration failed (unknown exception)");
        }
        const std::string origin = "plugin " + file;
        // A key this library registered built in, offered again with the same description, is the
        // same planner (e.g. libavin_planners_plugin.so beside the built-ins): skipped with a note.
        // Any other clash is an error, and nothing of the plugin is registered.
        auto sameAsBuiltIn = [&](const PlannerRegistryEntry &e) {
            const auto &old = registry.entry(e.key);
            return old.origin == BUILTIN_ORIGIN && old.description == e.description;
        };
        for (const auto &e : staging.entries)
            if (registry.contains(e.key) && !sameAsBuiltIn(e))
            {
                const auto &old = registry.entry(e.key);
                throw InputError(file, "",
                                 "planner plugin '" + info.name + "': planner key '" + e.key + "' is already registered" +
                                     (old.origin.empty() ? "" : " (by " + old.origin + ")") +
                                     "; nothing from this plugin was registered (rename the plugin's key, or leave "
                                     "out the other library's planners, e.g. avin_benchmark --no-builtin-planners)");
            }
        for (auto &e : staging.entries)
        {
            if (registry.contains(e.key))
            {
                info.skipped.push_back(e.key);
                continue;
            }
            info.keys.push_back(e.key);
            registry.add(e.key, e.description, std::move(e.allocator), origin);
        }
        if (!info.skipped.empty())
            OMPL_INFORM("planner plugin '%s' (%s): %zu planner key(s) already built in from the same library, "
                        "skipped (the built-in planners are used)",
                        info.name.c_str(), file.c_str(), info.skipped.size());
        registry.notePluginFile(file);
        return info;
    }

    std::vector<PluginInfo> loadPlannerPlugins(const std::vector<std::string> &paths, PlannerRegistry &registry)
    {
        std::vector<PluginInfo> out;
        for (const auto &p : paths)
            out.push_back(loadPlannerPlugin(p, registry));
        return out;
    }

    std::vector<std::string> splitPluginList(const std::string &list)
    {
        std::vector<std::string> out;
        std::stringstream ss(list);
        std::string item;
        while (std::getline(ss, item, ':'))
        {
            item = trim(item);
            if (!item.empty())
                out.push_back(item);
        }
        return out;
    }

    std::vector<std::string> pluginFilesFromEnvironment()
    {
        const char *v = std::getenv(AVIN_PLANNER_PLUGINS_ENV);
        return v == nullptr ? std::vector<std::string>{} : splitPluginList(v);
    }
}  // namespace avin::planning
