#pragma once
// NetworkConfig: the architecture of one planning network (VIN, HVIN, AVIN-2D or AVIN-SE2), Torch-free so
// that tools, model cards and the OMPL layer can read, write and validate it without LibTorch.
//
// Geometry (all networks): the input is an S x S robot-centred window, the robot at cell
// (S/2, S/2) (tensor index [b, 0, row, col]); cells outside the world are obstacles. AVIN's levels
// all have s = S / 2^(levels-1) cells per side: Level-1 is the central s x s crop at full
// resolution, each next level halves the resolution and doubles the covered side, the top level
// covers the whole window. In level-(l+1) coordinates level l is the block [m, s-m), m = s/4.
//
// AVIN-SE2 (the paper's "3D" variant) adds an orientation axis: level l has
// numOrientations / 2^(l-1) orientations (16 / 8 / 4), orientation o of level l+1 standing for
// orientations {2o, 2o+1} of level l (see src/learning/avin_se2.h).
#include <map>
#include <string>
#include <vector>

namespace avin::learning
{
    struct NetworkConfig
    {
        enum class Arch
        {
            VIN,    ///< Tamar et al.: one level, the whole window at full resolution
            HVIN,   ///< Tamar et al.'s appendix: VI on down-sampled copies, coarse to fine
            AVIN2D,  ///< the paper: levels of abstraction with learned features
            AVINSE2  ///< the paper's SE(2) ("3D") variant: footprint poses (x, y, heading)
        };

        /// Hard limits for configs read from untrusted files (model cards): a guard against
        /// absurd allocations, far above anything the paper uses.
        static constexpr int MAX_MAP_SIZE = 1024;
        static constexpr int MAX_K = 10000;
        static constexpr int MAX_FEATURES = 4096;
        static constexpr int MAX_LEVELS = 8;

        Arch arch = Arch::AVIN2D;
        /// S: side of the input window in cells.
        int mapSize = 32;
        /// Bellman updates. VIN: on the window. HVIN: on the coarsest level (each finer level
        /// then gets refineIterations more). AVIN: per level, all levels in lockstep. The first
        /// update starts from V = 0, i.e. from the reward alone; there are exactly K updates.
        int K = 15;
        /// Number of levels (VIN: always 1).
        int levels = 3;
        /// Width of the hidden reward features (Tamar's l_h = 150).
        int features = 150;
        /// Q channels of each Bellman convolution (A_q): 9 = 8 moves + stay, as in the authors'
        /// code for the 2D networks; AVIN-SE2: 10 (8 moves + 2 turns, the paper's actions);
        /// V = max over them.
        int qChannels = 9;
        /// Output logits: the 8 moves of the 2D grid world; AVIN-SE2: 10 (moves 0..7, turn -1,
        /// turn +1: the lattice's action order, search/se2_lattice.h).
        int numActions = 8;
        /// AVIN only: reward features (and abstraction-map channels for levels >= 2) per level;
        /// the paper's 1 / 2 / 6, Level-4: 10 (2D); 1 / 5 / 10, Level-4: 10 (SE(2)).
        std::vector<int> levelFeatures{1, 2, 6};
        /// HVIN only: Bellman updates on each finer level (Tamar: 2).
        int refineIterations = 2;
        /// AVIN only: one value-transition kernel for all levels (the authors' code) or one per
        /// level.
        bool sharedTransition = true;
        /// What the reactive policy (a linear layer, no bias) reads. StartQ: the Q values of the
        /// start cell after one more Bellman update (the paper's VIN and HVIN baselines, Tamar et
        /// al.: "policy on the start cell"). NeighbourValues: the state values of the start's 3 x 3
        /// neighbourhood (the paper's AVIN; VIN and HVIN models written before this field).
        enum class PolicyInput
        {
            NeighbourValues,
            StartQ
        };
        PolicyInput policyInput = PolicyInput::NeighbourValues;
        /// AVIN-SE2 only: orientations of Level-1 (the lattice's headings, 16); level l has
        /// numOrientations / 2^(l-1) (16 / 8 / 4), so it must be divisible by 2^(levels-1) with
        /// at least 2 orientations at the top level.
        int numOrientations = 16;
        /// AVIN-SE2 only: the robot whose wheel cells the footprint transform sums, by name
        /// (the built-in "centauro": wheels at (+-0.4 m, +-0.4 m)), and the metres per Level-1
        /// cell of the lattice it plans on (0.2 m). Fixed, not learned: they only define the
        /// footprint kernels.
        std::string footprint = "centauro";
        double resolution = 0.2;
        /// AVIN-SE2 only: the reward module of each level sees the footprint's reach of extra map
        /// cells around the level's s x s block (where the level's map extends that far: not at
        /// the top level), so the footprint transform of every pose of the block sums the
        /// rewards of the real cells under its wheels. Off: the block alone, cells beyond it
        /// reading as zero reward - a Level-1 neighbour of the start could not see an obstacle
        /// under a wheel 4 cells away. On in defaults(); model descriptions without the key
        /// ("footprint_context") were written before it existed and read as off.
        bool footprintContext = true;

        /// The paper's defaults for @p arch at window size @p mapSize. @p levels = 0 picks the
        /// paper's level count (VIN 1; HVIN and AVIN 3, or 4 from S = 128 on). K: VIN 1.25 S
        /// (40 at 32, 80 at 64); HVIN 1.25 x the coarsest side (10 at 32); AVIN 1.5 x VIN's K for
        /// an s x s map, rounded down (15 at 32, 30 at 64). Throws avin::InputError when the
        /// result is invalid (see validate()).
        static NetworkConfig defaults(Arch arch, int mapSize, int levels = 0);

        /// Side of each level map: AVIN s = S / 2^(levels-1); VIN and HVIN the finest side S.
        int levelSize() const;
        /// AVIN-SE2: orientations of level @p level (1-based): numOrientations / 2^(level-1);
        /// 1 for the 2D networks.
        int levelOrientations(int level) const;
        /// True for the SE(2) network (inputs carry a start heading; 10 actions).
        bool isSE2() const
        {
            return arch == Arch::AVINSE2;
        }

        /// Throws avin::InputError naming the field and what is wrong: sizes must be positive
        /// and within the MAX_* limits; AVIN needs S to be a multiple of 4 * 2^(levels-1) (so
        /// that m = s/4 >= 1 cell) and one feature count per level; HVIN needs S divisible by
        /// 2^(levels-1) with a coarsest side >= 2; numActions must be 8 (AVIN-SE2: 10);
        /// AVIN-SE2 needs S as AVIN2D, numOrientations divisible by 2^(levels-1) with >= 2 at
        /// the top level, a known footprint and a positive finite resolution.
        void validate() const;

        /// Flat key -> value description of the fields that matter for @p arch (for model
        /// cards and architecture checks when loading weights). Keys: arch, map_size, k,
        /// levels, features, q_channels, actions, and for HVIN refine_iterations, for AVIN
        /// level_features ("1,2,6") and shared_transition ("true"/"false"), for VIN and HVIN
        /// policy_input ("start_q" / "neighbour_values"), for AVIN-SE2 also
        /// orientations ("16"), footprint ("centauro"), resolution ("0.2", shortest
        /// round-trip decimal) and, when on, footprint_context ("true"; absent = off).
        std::map<std::string, std::string> describe() const;

        /// Inverse of describe(): unknown keys, malformed numbers and invalid configs throw
        /// avin::InputError; missing keys take defaults(arch, map_size, levels), except a VIN or
        /// HVIN description without policy_input: it was written before the key existed, when
        /// those policies read the neighbour values, so it reads as neighbour_values; likewise an
        /// AVIN-SE2 description without footprint_context reads as false.
        static NetworkConfig fromDescription(const std::map<std::string, std::string> &description);

        bool operator==(const NetworkConfig &other) const;
        bool operator!=(const NetworkConfig &other) const
        {
            return !(*this == other);
        }
    };

    /// "VIN", "HVIN", "AVIN2D", "AVINSE2".
    std::string archName(NetworkConfig::Arch arch);

    /// Inverse of archName(), case-insensitive, also accepting "AVIN" and "AVIN-2D" (AVIN2D),
    /// "AVIN-SE2" and "AVIN3D" (AVINSE2); throws avin::InputError for anything else.
    NetworkConfig::Arch parseArch(const std::string &name);
}  // namespace avin::learning
