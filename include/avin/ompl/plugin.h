#pragma once
// Planner plugins: shared libraries that add planners to a PlannerRegistry at run time.
//
// A plugin exports ONE C symbol, avin_planner_plugin, that returns a static description:
//
//   #include "avin/ompl/plugin.h"
//   static void registerPlanners(avin::planning::PlannerRegistrar &r)
//   {
//       r.add<MyPlanner>("myplanner", "My planner: one line for --list-planners");
//   }
//   AVIN_PLANNER_PLUGIN("my_planners", "1.0", registerPlanners)
//
// Build it as a MODULE library with -fvisibility=hidden, linked against the shared libompl.so
// (never a static OMPL: a second copy has its own RNG seed and output handler).
//
// The handshake: the host reads abiVersion and omplVersionValue (the first two fields, whose
// layout never changes) BEFORE it calls anything in the plugin, and refuses a plugin built for
// another plugin ABI (AVIN_PLUGIN_ABI_VERSION) or another OMPL (OMPL_VERSION_VALUE), because C++
// types (std::string, std::function, ompl::base::Planner) cross the boundary. Only then is
// registerPlanners called; its registrations are committed all together, so a plugin whose key
// collides with a registered one adds nothing.
//
// Host side: loadPlannerPlugin(path, registry). Libraries are opened with RTLD_NOW (missing
// symbols fail at load time) | RTLD_LOCAL | RTLD_NODELETE (never unloaded: planners' vtables live
// in them). The benchmark runner loads the files named in the cfg ([benchmark] plugins = a.so:b.so)
// and in the environment variable AVIN_PLANNER_PLUGINS (':'-separated).
#include <cstdint>
#include <string>
#include <vector>

#include <ompl/config.h>

#include "avin/ompl/planner_registry.h"

/** The plugin ABI of this header. Bump it whenever PlannerRegistrar, AvinPlannerPluginInfo or the
 *  meaning of a field changes. */
#define AVIN_PLUGIN_ABI_VERSION 1u
/** The one symbol a plugin exports. */
#define AVIN_PLANNER_PLUGIN_SYMBOL "avin_planner_plugin"
/** The environment variable the runner reads plugin files from (':'-separated). */
#define AVIN_PLANNER_PLUGINS_ENV "AVIN_PLANNER_PLUGINS"

extern "C"
{
    /** What a plugin's entry point returns (a pointer to static storage). */
    struct AvinPlannerPluginInfo
    {
        std::uint32_t abiVersion;        ///< AVIN_PLUGIN_ABI_VERSION the plugin was built with (first, forever)
        std::uint32_t omplVersionValue;  ///< OMPL_VERSION_VALUE the plugin was built with (second, forever)
        const char *name;                ///< plugin name, for messages
        const char *version;             ///< plugin version, for messages
        /** Registers the plugin's planners; may throw (e.g. avin::InputError for a bad key). */
        void (*registerPlanners)(avin::planning::PlannerRegistrar &registrar);
    };
    /** Type of the entry point avin_planner_plugin. */
    typedef const AvinPlannerPluginInfo *(*AvinPlannerPluginEntry)();
}

// What the plugin reports; a test fixture overrides them to build a mismatching plugin.
#ifndef AVIN_PLUGIN_BUILD_ABI_VERSION
#define AVIN_PLUGIN_BUILD_ABI_VERSION AVIN_PLUGIN_ABI_VERSION
#endif
#ifndef AVIN_PLUGIN_BUILD_OMPL_VERSION_VALUE
#define AVIN_PLUGIN_BUILD_OMPL_VERSION_VALUE OMPL_VERSION_VALUE
#endif

/** Defines the plugin's entry point (use once, at namespace scope, in one source file). */
#define AVIN_PLANNER_PLUGIN(NAME, VERSION, REGISTER_FUNCTION)                                             \
    extern "C" __attribute__((visibility("default"))) const AvinPlannerPluginInfo *avin_planner_plugin() \
    {                                                                                                     \
        static const AvinPlannerPluginInfo info{AVIN_PLUGIN_BUILD_ABI_VERSION,                            \
                                                AVIN_PLUGIN_BUILD_OMPL_VERSION_VALUE, NAME, VERSION,      \
                                                &REGISTER_FUNCTION};                                      \
        return &info;                                                                                     \
    }

namespace avin::planning
{
    /** A loaded plugin. */
    struct PluginInfo
    {
        std::string path;  ///< canonical file path
        std::string name;
        std::string version;
        std::vector<std::string> keys;  ///< the planner keys it registered
        /** Keys it offered that this library had already registered built in (same planner, same
         *  description): skipped, the built-in planner stays. */
        std::vector<std::string> skipped;
    };

    /** Loads one plugin into @p registry. Loading the same file (canonical path) into the same
     *  registry again is a no-op that returns its keys.
     *  @throws avin::InputError naming the file for: a missing file, a library dlopen refuses
     *  (dlerror's message), a missing avin_planner_plugin symbol, an ABI or OMPL version mismatch,
     *  or a failed registration (e.g. a key that is already registered). */
    PluginInfo loadPlannerPlugin(const std::string &path, PlannerRegistry &registry);
    /** Loads plugins in order (skipping files already loaded). */
    std::vector<PluginInfo> loadPlannerPlugins(const std::vector<std::string> &paths, PlannerRegistry &registry);
    /** Splits a ':'-separated list (empty items dropped). */
    std::vector<std::string> splitPluginList(const std::string &list);
    /** The files named in the environment variable AVIN_PLANNER_PLUGINS (none if unset). */
    std::vector<std::string> pluginFilesFromEnvironment();
}  // namespace avin::planning
