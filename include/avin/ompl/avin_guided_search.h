#pragma once
// AVINGuidedSearch: complete, bounded-suboptimal search over the SE(2) lattice, guided by an AVIN
// value map. Torch-free header (the network sits behind avin::learning::Model).
#include <atomic>
#include <memory>
#include <string>

#include "avin/ompl/lattice_astar.h"
#include "avin/search/focal_search.h"

namespace avin::learning
{
    class Model;
    class ValueCalibration;
}  // namespace avin::learning

namespace avin::planning
{
    /**
       @anchor gAVINGuidedSearch
       @par Short description
       The lattice, anchors, goal handling and approximate solutions of LatticeAStar, with the search
       guided by an AVIN network:
       - mode "focal" (default): focal search. OPEN is ordered by the admissible `heuristic`
         (default dijkstra2d_turn, the strongest classical one); among the states with f <= bound x
         f_min the one with the least *guide* estimate is expanded. Cost <= bound x the lattice
         optimum, complete. The guide (`guide`): "avin" = the calibrated AVIN value map (run
         `network_calls` times per query, default once, centred on the start; see
         avin::learning::ValueMap) plus the turn cost to the goal heading; "classical" = the
         admissible heuristic itself (the ablation without a network).
       - mode "weighted": weighted A* with f = g + bound x h_guide (h_guide as above). Complete, but
         the guide is not admissible, so there is no cost bound; reported for comparison.
       - mode "repair": rollout then repair. The pure AVIN-SE2 policy (`model` must be an AVIN-SE2
         model; as AVINRollout with subgoals on) runs from the start; it stops after
         2 x ceil(h(start)) + 16 actions (h = dijkstra2d_turn in cells, each action costs at least
         about one cell; the paper's success limit is twice the optimal actions), or once 16 actions
         in a row have not lowered the least h seen so far. If it reaches the goal that is the
         solution (no search at all). Otherwise
         a focal search (bound, classical guide) runs from the visited pose with the least
         admissible cost-to-go to the goal, and the solution is the rollout up to that pose plus
         the searched rest; if the goal is unreachable from there, the search is rerun from the
         start, so the mode is complete. No cost bound (the rollout part is the policy's).
         Expansions count the search only; the rollout's network calls are reported separately;
         search time includes the rollout (its inference is also reported on its own).
       The network sees the lattice's any-heading-free cells as its 2D map (the cells where some
       heading of the footprint is valid), the same relaxation the dijkstra2d heuristics use.

       Parameters: mode, bound (>= 1), guide, heuristic, model (file), calibration (file; default
       <model>.calib.json), network_calls. Progress: expansions, network calls, inference time,
       rollout steps.

       @par External documentation
       J. Pearl, J. H. Kim, Studies in Semi-Admissible Heuristics, IEEE TPAMI 4(4), 1982 (focal
       search). D. Schleich, T. Klamt, S. Behnke, Value Iteration Networks on Multiple Levels of
       Abstraction, RSS 2019.
    */
    /** \brief AVIN-guided bounded-suboptimal search over the SE(2) footprint lattice */
    class AVINGuidedSearch : public LatticeAStar
    {
    public:
        explicit AVINGuidedSearch(const ompl::base::SpaceInformationPtr &si, FootprintWorldPtr world = nullptr);
        ~AVINGuidedSearch() override;

        void setup() override;
        void clear() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;

        /** \brief focal | weighted | repair. @throws std::invalid_argument otherwise. */
        void setMode(const std::string &mode);
        std::string getMode() const;
        /** \brief The suboptimality bound (focal) or heuristic weight (weighted), >= 1. */
        void setBound(double bound);
        double getBound() const
        {
            return bound_;
        }
        /** \brief avin | classical. */
        void setGuide(const std::string &guide);
        std::string getGuide() const;
        /** \brief Model file (AVIN-2D, VIN or HVIN); loaded at setup(). */
        void setModel(const std::string &path);
        std::string getModel() const
        {
            return modelPath_;
        }
        /** \brief Calibration file; "" = <model>.calib.json. */
        void setCalibration(const std::string &path);
        std::string getCalibration() const
        {
            return calibrationPath_;
        }
        /** \brief Network calls per query (tiles along the 2D path), >= 1. */
        void setNetworkCalls(int calls);
        int getNetworkCalls() const
        {
            return networkCalls_;
        }

        std::size_t getNetworkCallsMade() const
        {
            return callsMade_.load(std::memory_order_relaxed);
        }
        double getInferenceTime() const
        {
            return inferenceTime_.load(std::memory_order_relaxed);
        }
        /** \brief Repair mode: actions of the last solve()'s rollout. */
        std::size_t getRolloutSteps() const
        {
            return rolloutSteps_.load(std::memory_order_relaxed);
        }

    protected:
        LatticeOutcome searchLattice(const LatticeQuery &query) override;
        /** \brief Mode repair: the rollout, then a search from where it is nearest to the goal. */
        LatticeOutcome rolloutThenRepair(const LatticeQuery &query);
        /** \brief Loads and checks the AVIN-SE2 rollout model. @throws std::runtime_error. */
        void setupRepair();

        enum class Mode
        {
            Focal,
            Weighted,
            Repair
        };
        Mode mode_{Mode::Focal};
        double bound_{1.05};
        bool avinGuide_{true};
        std::string modelPath_;
        std::string calibrationPath_;
        int networkCalls_{1};
        std::string loadedModelPath_, loadedCalibrationPath_;
        std::shared_ptr<const learning::Model> model_;
        std::shared_ptr<const learning::ValueCalibration> calibration_;
        std::unique_ptr<search::FocalSearch<search::SE2LatticeEnvironment>> focal_;
        // Atomic: the Benchmark harness reads the progress properties from its own thread.
        std::atomic<std::size_t> callsMade_{0};
        std::atomic<double> inferenceTime_{0.0};
        std::atomic<std::size_t> rolloutSteps_{0};
        std::atomic<std::size_t> rolloutSubgoalSteps_{0};
        std::string rolloutOutcome_{"none"};
    };

    using AVINGuidedSearchPtr = std::shared_ptr<AVINGuidedSearch>;
}  // namespace avin::planning
