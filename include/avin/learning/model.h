#pragma once
// A trained planning network (VIN, HVIN, AVIN-2D) behind a Torch-free interface (pimpl): the OMPL
// layer, the tools and users include this header without paying for <torch/torch.h>.
//
// Model files: a LibTorch archive holding a format tag, the architecture (NetworkConfig::describe())
// and the weights. Loading checks the tag and, when asked, the expected architecture, and names
// what was expected and what was found. A model card (JSON) travels beside it as <file>.json.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avin/data/rollout.h"
#include "avin/learning/network_config.h"

namespace avin::learning
{
    class Model
    {
    public:
        /** A freshly initialised network (weights from @p seed). */
        static Model create(const NetworkConfig &config, std::uint64_t seed);
        /** Loads a model file. With @p expected, a different architecture or size is an error.
         *  Throws avin::InputError naming the file for missing, corrupted or foreign files. */
        static Model load(const std::string &path, const NetworkConfig *expected = nullptr);
        /** Writes the model file atomically. */
        void save(const std::string &path) const;

        const NetworkConfig &config() const;
        std::int64_t parameterCount() const;
        /** Intra-op threads for inference (1 is fastest for batch-1 rollouts). */
        static void setThreads(int threads);

        /** Logits [B x numActions] for a batch of windows (row-major into @p logits). */
        void logits(data::WindowBatch &windows, std::vector<float> &logits) const;
        /** Argmax action per window; with windows.allowed, the best allowed one (a window that allows
         *  nothing keeps its unmasked argmax). */
        void act(data::WindowBatch &windows, std::vector<int> &actions) const;
        /** Final state values of a forward pass, per window and level. Geometry of level l (0 = the
         *  finest): `side` x `side` cells, each covering `cellSize(l)` x `cellSize(l)` window cells,
         *  centred on the window centre (the robot): window cell (wx, wy) lies in level cell
         *  ((wx - origin(l)) / cellSize(l), ...) when that is inside [0, side). VIN: one level of
         *  side S; HVIN: its finest level (side S); AVIN: L levels of side s = S / 2^(L-1), level l
         *  covering the central S / 2^(L-1-l) cells at 2^l window cells per level cell. */
        struct ValueLevels
        {
            int batch{0};
            int levels{0};
            int side{0};
            int windowSize{0};
            std::vector<float> data;  ///< [batch][level][row = y][col = x]
            int cellSize(int level) const
            {
                return 1 << level;
            }
            int origin(int level) const
            {
                return windowSize / 2 - side * cellSize(level) / 2;
            }
            float at(int b, int level, int row, int col) const
            {
                return data[((static_cast<std::size_t>(b) * levels + level) * side + row) * side + col];
            }
        };
        /** Runs the network on @p windows and returns its final value maps (no logits). */
        void values(data::WindowBatch &windows, ValueLevels &out) const;

        /** The network as a rollout policy. The Model must outlive the returned callback. */
        data::BatchPolicy policy() const;

        /** Internal: the implementation (torch module), for the trainer. */
        struct Impl;
        std::shared_ptr<Impl> impl() const
        {
            return impl_;
        }

    private:
        explicit Model(std::shared_ptr<Impl> impl) : impl_(std::move(impl))
        {
        }
        std::shared_ptr<Impl> impl_;
    };

    /** The text of a model card (`<model>.json`), read with the checks of avin::readInputFile (a
     *  regular file of at most 16 MiB); throws avin::InputError naming @p cardPath. */
    std::string readModelCardText(const std::string &cardPath);

    /** The 2D move rule of the data a model file was trained on, from its card (`<modelPath>.json`,
     *  entry dataset.corner_cutting): true = diagonal moves may pass between two blocked cells.
     *  Empty when there is no card or the card has no such entry (cards written before the rule was
     *  recorded, whose data had no corner cutting). Throws avin::InputError naming the card when it
     *  is not valid JSON or the entry is not a boolean. */
    std::optional<bool> cardCornerCutting(const std::string &modelPath);

    /** Peak resident set size of this process so far, in MiB (VmHWM). */
    double peakRssMiB();
}  // namespace avin::learning
