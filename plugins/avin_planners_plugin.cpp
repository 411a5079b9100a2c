// libavin_planners_plugin.so: this library's planners as a planner plugin, for hosts that do not
// link AVIN-OMPL (or avin_benchmark --no-builtin-planners). It registers exactly the list of
// registerLibraryPlanners(), so a planner added there reaches the plugin too.
#include "avin/ompl/plugin.h"

namespace
{
    void registerAvinPlanners(avin::planning::PlannerRegistrar &registrar)
    {
        avin::planning::registerLibraryPlanners(registrar);
    }
}  // namespace

AVIN_PLANNER_PLUGIN("avin_planners", "0.1.0", registerAvinPlanners)
