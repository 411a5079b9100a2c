#pragma once
// PlannerRegistry: cfg planner key -> ompl::base::PlannerAllocator, plus the strict parameter
// handling the benchmark runner uses (planner parameters and problem.* parameters).
//
//   avin::planning::PlannerRegistry registry = avin::planning::PlannerRegistry::withDefaults();
//   ompl::base::PlannerPtr p = registry.allocate("rrtconnect", si);      // og::RRTConnect
//   avin::planning::setPlannerParameter(*p, "range", "2.5");              // strict: errors, not warnings
//
// Keys are OMPL.app's ompl_benchmark names (rrtconnect, bitstar, kpiece, ...) plus this library's
// planners (latticeastar, grid2dastar, ...). Keys are matched exactly (OMPL.app matches prefixes
// and ignores unknown names; we report them with the list of known keys).
//
// Adding a planner is one line in registerLibraryPlanners() (src/ompl/planner_registry.cpp):
//   r.add<AVINRollout>("avinrollout", "AVIN policy rollout (learned, fast, not complete)");
// The shipped plugin (plugins/) registers the same list, so the line reaches both.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

namespace avin::planning
{
    struct PlannerConfig;

    /** What planner plugins (and the built-in lists) register planners through. A plugin only sees
     *  this interface (a vtable call into the host), so it needs no symbol of the host library. */
    class PlannerRegistrar
    {
    public:
        /** Registers @p key: lowercase letters, digits and '_', starting with a letter; not "problem".
         *  @p description is one line for --list-planners. @throws avin::InputError for an invalid
         *  or already registered key. */
        virtual void add(const std::string &key, const std::string &description,
                         ompl::base::PlannerAllocator allocator) = 0;

        /** Registers planner type @p P (constructible from a SpaceInformationPtr). */
        template <class P>
        void add(const std::string &key, const std::string &description)
        {
            add(key, description, [](const ompl::base::SpaceInformationPtr &si) -> ompl::base::PlannerPtr {
                return std::make_shared<P>(si);
            });
        }

    protected:
        ~PlannerRegistrar() = default;
    };

    /** The origin of the planners this library registers built in (PlannerRegistry::withDefaults). */
    inline constexpr const char *BUILTIN_ORIGIN = "AVIN-OMPL";

    /** One registered planner. */
    struct PlannerRegistryEntry
    {
        std::string key;
        std::string description;
        ompl::base::PlannerAllocator allocator;
        std::string origin;  ///< "OMPL", "AVIN-OMPL", or the plugin file it came from
    };

    /** cfg key -> planner allocator. Copyable; a copy shares the allocators. */
    class PlannerRegistry final : public PlannerRegistrar
    {
    public:
        /** An empty registry. */
        PlannerRegistry() = default;
        PlannerRegistry(const PlannerRegistry &) = default;
        PlannerRegistry &operator=(const PlannerRegistry &) = default;
        PlannerRegistry(PlannerRegistry &&) = default;
        PlannerRegistry &operator=(PlannerRegistry &&) = default;
        ~PlannerRegistry() = default;

        /** The stock OMPL geometric planners and this library's planners. */
        static PlannerRegistry withDefaults();
        /** Only the stock OMPL geometric planners (e.g. to take this library's from the plugin). */
        static PlannerRegistry withOmplPlanners();

        using PlannerRegistrar::add;
        void add(const std::string &key, const std::string &description,
                 ompl::base::PlannerAllocator allocator) override;
        /** As add(), recording where the entry came from. */
        void add(const std::string &key, const std::string &description, ompl::base::PlannerAllocator allocator,
                 const std::string &origin);

        bool contains(const std::string &key) const;
        /** The sorted keys. */
        std::vector<std::string> keys() const;
        /** @throws avin::InputError "unknown planner 'k' (known: ...)". */
        const PlannerRegistryEntry &entry(const std::string &key) const;
        const std::map<std::string, PlannerRegistryEntry> &entries() const
        {
            return entries_;
        }
        /** A new planner for @p si. @throws avin::InputError for an unknown key, avin::Error when the
         *  allocator throws or returns null. */
        ompl::base::PlannerPtr allocate(const std::string &key, const ompl::base::SpaceInformationPtr &si) const;

        /** Plugin files loaded into this registry (canonical paths; loadPlannerPlugin keeps it). */
        const std::vector<std::string> &pluginFiles() const
        {
            return pluginFiles_;
        }
        void notePluginFile(const std::string &canonicalPath)
        {
            pluginFiles_.push_back(canonicalPath);
        }

        /** Why @p key cannot be a registry key ("" when it can). */
        static std::string checkKey(const std::string &key);

    private:
        std::map<std::string, PlannerRegistryEntry> entries_;
        std::vector<std::string> pluginFiles_;
    };

    /** Registers the stock OMPL 1.5.2 geometric planners under OMPL.app's cfg names. */
    void registerOmplPlanners(PlannerRegistrar &registrar);
    /** Registers this library's planners (latticeastar, grid2dastar, ...). */
    void registerLibraryPlanners(PlannerRegistrar &registrar);

    /** The planner's parameter names (params().getParamNames), sorted. */
    std::vector<std::string> plannerParameterNames(const ompl::base::Planner &planner);

    /** Why @p value is not a valid value for @p param ("" when it is): strict parsing by the
     *  parameter's C++ type (bool: 0/1/true/false; integers: whole numbers in range, no sign for
     *  unsigned types; reals: finite numbers; char: one character). OMPL itself would turn "abc"
     *  into true for a bool, wrap "-5" for an unsigned and throw for a malformed double. */
    std::string checkParameterValue(const ompl::base::GenericParam &param, const std::string &value);

    /** Sets the declared planner parameter @p name. @throws avin::InputError ("source:line N: ...")
     *  for an unknown name (listing the planner's parameters), a malformed value, or a value the
     *  planner rejects (its setter returns false or throws). */
    void setPlannerParameter(ompl::base::Planner &planner, const std::string &name, const std::string &value,
                             const std::string &source = "", int line = 0);

    /** Allocates and configures the planner of a cfg [planner] entry: key, parameters, name.
     *  (Its problem.* context is applied by the runner, per run.) */
    ompl::base::PlannerPtr configurePlanner(const PlannerRegistry &registry, const PlannerConfig &config,
                                            const ompl::base::SpaceInformationPtr &si, const std::string &source);

    /** The problem.* parameters of one problem, applied as OMPL.app does, but strictly:
     *  - every SpaceInformation / state-space parameter (si->params(): longest_valid_segment_fraction,
     *    valid_segment_count_factor, projection.cellsize.<i>, projection.cellsize_factor, ...);
     *  - sampler = uniform | gaussian | obstacle_based | max_clearance | bridge_test (the valid state
     *    sampler allocator);
     *  - objective.threshold = <cost> (when an objective is given).
     *  After a change the SpaceInformation is set up again (OMPL 1.5.2 only recomputes the longest
     *  valid segment in setup(), so a changed fraction would otherwise have no effect). */
    class ProblemParameters
    {
    public:
        explicit ProblemParameters(ompl::base::SpaceInformationPtr si,
                                   ompl::base::OptimizationObjectivePtr objective = nullptr);

        /** The known names, sorted. */
        std::vector<std::string> names() const;
        /** Applies one parameter. @throws avin::InputError for an unknown name (listing the known
         *  ones) or a malformed or rejected value. */
        void set(const std::string &name, const std::string &value, const std::string &source = "", int line = 0);

        /** The values of all parameters (exact for the SpaceInformation's own ones). */
        struct Snapshot
        {
            double longestValidSegmentFraction{0.01};
            unsigned int validSegmentCountFactor{1};
            std::vector<double> cellSizes;
            std::string sampler;
            double objectiveThreshold{0.0};
            std::map<std::string, std::string> other;
        };
        Snapshot save() const;
        /** Restores @p snapshot (then sets the SpaceInformation up again if anything changed). */
        void restore(const Snapshot &snapshot);

    private:
        void resetup();

        ompl::base::SpaceInformationPtr si_;
        ompl::base::OptimizationObjectivePtr objective_;
        std::string sampler_;
    };
}  // namespace avin::planning
