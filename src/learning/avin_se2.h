#pragma once
// Internal header (includes Torch): AVIN-SE2, the paper's "3D" variant for footprint planning on
// the SE(2) lattice (search/se2_lattice.h: 16 headings; actions 0..7 moves at fixed heading,
// 8 turn -1, 9 turn +1).
//
// Inputs: occupancy [B, 1, S, S] (1 = obstacle), goal [B, 1, S, S] (0 everywhere but the goal
// cell, which holds goal heading + 1, i.e. 1..16: data::fillWindow with se2 = true), start
// heading int64 [B] (0..15). Tensor index [b, 0, row = y, col = x]; the robot at (S/2, S/2).
// Output: logits [B, 10] in the lattice's action order.
//
// Levels: as AVIN-2D (s = S / 2^(L-1) cells per side, Level-1 the central crop, each next level
// half the resolution), plus an orientation axis: level l has O_l = O_1 / 2^(l-1) orientations
// (16 / 8 / 4).
//
// Orientation mapping between levels: orientation o of level l+1 stands for orientations
// {2o, 2o+1} of level l (so Level-3 orientation p stands for Level-1 headings 4p .. 4p+3). Fine ->
// coarse takes the max over the pair (and over the 2x2 cells), coarse -> fine copies the coarse
// value to both. A coarse orientation's footprint is taken at the mean angle of the Level-1
// headings it stands for: Level-2 o at (2o + 0.5) * 22.5 deg, Level-3 p at (4p + 1.5) * 22.5 deg.
//
// Footprint transform (fixed, not learned): reward(f, o, x, y) = sum over the cells under the
// wheels of the pose (x, y, o) of reward(f, o, cell). With NetworkConfig::footprintContext (the
// default) the reward module runs on the level's block widened by the footprint's reach, so
// those cells are real map cells also for the poses at the block's edge; without it (models
// written before), cells outside the block read as zero. The cells are
// the lattice's collision model evaluated at the level's resolution (levelFootprintCells): every
// cell that shares an area with a wheel contact box, each counted once. At Level-1 they are
// exactly SE2LatticeGeometry::poseCells (the same call with the same arguments). At coarser
// levels the boxes shrink with the cell size; a wheel box that straddles a coarse cell boundary
// (its centre on or within half a box of the boundary) counts in every cell it overlaps - the same
// "shared area" rule the lattice applies at Level-1, which never drops an occupied cell a wheel
// may stand on. (For Centauro at 0.2 m with the mean-angle convention above no coarse wheel lies
// near a boundary: Level-2 offsets (+-1, +-1)-like, Level-3 a 4-neighbour cross; see the tests.)
//
// Channel layout: a level's reward head outputs F_l * O_l channels, feature-major (channel
// f * O_l + o); the VI module folds orientations into the batch: each (sample, level,
// orientation) is one image whose channels are the orientation-rolled neighbourhood
// [o-1, o, o+1] (cyclic) of that level's padded maps, so the 3D Bellman convolution
// (3 orientations x 3 x 3 cells) is one plain 2D convolution over all levels and orientations.
#include <torch/torch.h>

#include <vector>

#include "avin/grid/footprint.h"
#include "networks.h"

namespace avin::learning
{
    /// The footprint of NetworkConfig::footprint (throws avin::InputError for an unknown name).
    grid::Footprint networkFootprint(const NetworkConfig &config);

    /// Cells (dx, dy) relative to the base cell under the wheels of @p footprint, for each of the
    /// @p orientations orientations of a level whose cells are @p scale Level-1 cells wide
    /// (scale 2^(l-1)), the base at the centre of its cell: Footprint::coveredCells at the
    /// resolution @p resolution * @p scale and the mean angle of the @p numHeadings Level-1
    /// headings the orientation stands for ((f o + (f-1)/2) * 2 pi / numHeadings, f =
    /// numHeadings / orientations). Sorted, unique.
    std::vector<std::vector<grid::CellOffset>> levelFootprintCells(const grid::Footprint &footprint, double resolution,
                                                                   int numHeadings, int orientations, int scale);

    /// The inter-level and cyclic-orientation padding of AVIN-SE2, as gathers over index tensors
    /// built at construction. A "rolled" map of level l is [B * O_l, 3 * C, s+2, s+2]: image
    /// (b, o) holds, channel-major by d = 0, 1, 2, the padded maps of orientation (o + d - 1) mod
    /// O_l (C channels each). Ring cell (p, q) of orientation o' of level l reads level l+1 at
    /// orientation o' / 2 and the coarse cell of LevelPadding (m + floor((p-1)/2), ...); the top
    /// level's ring is zero. The wrapped orientation planes carry their own ring (no zero planes).
    class OrientedLevelPadding
    {
    public:
        /// @p orientations[l]: orientations of level l+1 (each the half of the previous one).
        OrientedLevelPadding(int levelSize, std::vector<int> orientations);

        int levelSize() const
        {
            return s_;
        }
        int levels() const
        {
            return static_cast<int>(orientations_.size());
        }
        int orientations(int level) const
        {
            return orientations_[static_cast<std::size_t>(level)];
        }
        /// Sum of the orientations of all levels: images per sample in rollValues().
        int totalOrientations() const
        {
            return totalOrientations_;
        }

        /// @p rewards[l] [B, F_l, O_l, s, s] -> rolled [B * O_l, 3 F_l, s+2, s+2] (channel
        /// d * F_l + f). The ring of each level holds the mean over all features of the next level
        /// at that place (the same value for every feature).
        std::vector<torch::Tensor> rollRewards(const std::vector<torch::Tensor> &rewards) const;

        /// Fine -> coarse, in place on a copy: values flat [B, sum_l O_l s^2] (level-major, each
        /// [O_l, s, s]) -> the same where level l+1's block [m, s-m) at orientation o is the max of
        /// level l over the orientations {2o, 2o+1} and the 2x2 cells, from Level-1 upwards.
        torch::Tensor exchangeValues(const torch::Tensor &values) const;

        /// Coarse -> fine with cyclic orientations: values flat [B, sum O_l s^2] -> rolled
        /// [B * sum O_l, 3, s+2, s+2] (images level-major, then orientation, per sample).
        torch::Tensor rollValues(const torch::Tensor &values) const;

        /// rollValues(exchangeValues(v)) without the intermediate concatenation.
        torch::Tensor exchangeAndRoll(const torch::Tensor &values) const;

    private:
        std::vector<torch::Tensor> exchangedLevels(const torch::Tensor &values) const;

        int s_;
        int m_;
        std::vector<int> orientations_;
        std::vector<std::int64_t> valueOffset_;  ///< start of level l in the flat values
        int totalOrientations_{0};
        std::vector<torch::Tensor> rewardIndex_;  ///< per level, into [R_l | mean_{l+1} | 0]
        torch::Tensor valueIndex_;                ///< into [values | 0]
        torch::Tensor blockMask_;                 ///< [s, s] bool: the block [m, s-m)^2
    };

    /// AVIN-SE2 (see the top of this file and reference/paper-spec.md, "SE(2) variant"):
    /// - abstraction: as AVIN-2D (conv 3x3 + max-pool 2x2; features 1 / 5 / 10); goals max-pooled
    ///   (the heading code passes unchanged);
    /// - reward: Level-1 convs on [O1, G1]: 2 -> 10 (5x5), 10 -> 30 (3x3), 30 -> 60 (3x3) (the
    ///   paper's two more convolutions, the authors' code's widths); Level-2 on [O2, G2]:
    ///   -> 90 (5x5), 90 -> 120 (3x3) (one more); Level >= 3: -> features (150, 3x3). As in the
    ///   2D paper figure, level l's last hidden map H_l is abstracted (D_l = conv 3x3 + max-pool,
    ///   zero-padded into [m, s-m)) and fused into level l+1 by a 1x1 conv over [H'_{l+1}, D_l].
    ///   Head R_l = conv 1x1 (no bias) -> F_l * O_l channels, then the footprint transform.
    ///   Linear throughout, as VIN.
    /// - VI: Q_l = 3D conv (3 orientations x 3 x 3, pad 0 on the padded maps) over [padded R_l,
    ///   padded V_l], A_q = 10 channels; V_l = max over them; K updates from V = 0, all levels in
    ///   lockstep, values exchanged between levels before every update but the first; value
    ///   transition shared by all levels (default) or per level, zero-initialised.
    /// - policy: FC (no bias) over the 10 neighbour states of the start (s/2, s/2, h) in the final
    ///   Level-1 values: the 8 cells around it at heading h (in the lattice's move order), then
    ///   the start cell at headings h-1 and h+1 (mod O_1).
    class AvinSe2Impl : public PlanningNetworkImpl
    {
    public:
        explicit AvinSe2Impl(const NetworkConfig &config);

        /// Throws avin::InputError: AVIN-SE2 needs the start heading.
        NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal, ForwardTrace *trace = nullptr) override;
        NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal, const torch::Tensor &heading,
                          ForwardTrace *trace) override;

        /// The footprint transform of level @p level (1-based) on raw rewards [B, F_l * O_l, H, W]
        /// (any H, W; zero outside) -> [B, F_l * O_l, H - 2 margin, W - 2 margin]: with
        /// @p margin > 0 (at most the level's footprint reach) the outer @p margin cells are
        /// context only, read by the wheels of the inner poses.
        torch::Tensor footprintTransform(int level, const torch::Tensor &rawReward, std::int64_t margin = 0) const;
        /// Cells of footprint context the reward module of level @p level (1-based) sees around
        /// the s x s block on each side (NetworkConfig::footprintContext; 0 when off).
        int contextMargin(int level) const
        {
            return contextMargin_.at(static_cast<std::size_t>(level - 1));
        }
        /// The wheel cells of level @p level (1-based) per orientation.
        const std::vector<std::vector<grid::CellOffset>> &footprintCells(int level) const
        {
            return footprintCells_[static_cast<std::size_t>(level - 1)];
        }
        const OrientedLevelPadding &padding() const
        {
            return padding_;
        }
        /// The fixed footprint kernel of level @p level (1-based): [F_l O_l, 1, k, k], depthwise.
        const torch::Tensor &footprintKernel(int level) const
        {
            return footprintKernel_.at(static_cast<std::size_t>(level - 1));
        }
        /// Hidden conv widths and kernel sizes of level @p level (1-based), in order.
        static std::vector<std::pair<int, int>> hiddenLayers(int level, int features);

    private:
        int mapChannels(int level) const;

        std::vector<torch::nn::Conv2d> abstraction_;         ///< levels 2..L
        std::vector<std::vector<torch::nn::Conv2d>> hidden_; ///< levels 1..L: the H'_l chain
        std::vector<torch::nn::Conv2d> down_;                ///< levels 1..L-1: D_l's conv 3x3
        std::vector<torch::nn::Conv2d> fuse_;                ///< levels 2..L: 1x1 over [H'_l, D_{l-1}]
        std::vector<torch::nn::Conv2d> reward_;              ///< levels 1..L: -> F_l O_l, 1x1, no bias
        std::vector<torch::Tensor> qReward_;                 ///< levels 1..L: [A, F_l, 3, 3, 3]
        /// [A, 1, 3, 3, 3] shared, or [L A, 1, 3, 3, 3] (level l's block at rows l A ..).
        torch::Tensor transition_;
        torch::nn::Linear policy_{nullptr};

        // Fixed (not parameters, not saved in model files: rebuilt from the config).
        std::vector<std::vector<std::vector<grid::CellOffset>>> footprintCells_;
        std::vector<torch::Tensor> footprintKernel_;  ///< per level [F_l O_l, 1, k, k]
        std::vector<int> footprintRadius_;            ///< per level (k - 1) / 2
        std::vector<int> contextMargin_;              ///< per level, see contextMargin()
        torch::Tensor neighbourIndex_;                ///< [O_1, 10] into Level-1's [O_1 s s]
        OrientedLevelPadding padding_;
    };
    TORCH_MODULE(AvinSe2);
}  // namespace avin::learning
