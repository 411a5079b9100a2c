#pragma once
// Internal (includes Torch): what lies behind avin::learning::Model.
#include <torch/torch.h>

#include "avin/grid/error.h"
#include "avin/learning/model.h"
#include "networks.h"

namespace avin::learning
{
    struct Model::Impl
    {
        NetworkConfig config;
        PlanningNetwork net{nullptr};
        torch::Device device{torch::kCPU};
    };

    /** The first line of @p text, at most 300 characters (LibTorch's messages carry source excerpts). */
    std::string firstLine(const std::string &text);

    /** [B, 1, S, S] float tensors over the batch's buffers (no copy on CPU). */
    torch::Tensor occupancyTensor(data::WindowBatch &w, const torch::Device &device);
    torch::Tensor goalTensor(data::WindowBatch &w, const torch::Device &device);
    /** The start heading per window as int64 [B] for SE(2) networks; undefined for the 2D ones. */
    torch::Tensor headingTensor(const NetworkConfig &config, data::WindowBatch &w, const torch::Device &device);

    /** Opens a model or checkpoint archive (@p what names it in messages) after checking that it is a
     *  regular file; every failure of LibTorch's reader becomes avin::InputError naming @p path. */
    void openArchive(torch::serialize::InputArchive &archive, const std::string &path, const std::string &what);

    /** Runs @p read (which reads from an archive of @p path) and turns whatever LibTorch throws
     *  (c10::Error, TorchScript parse errors, std::out_of_range, std::bad_alloc, ...) into
     *  avin::InputError "<path>: <problem>: ..."; avin::Error passes through unchanged. */
    template <typename F>
    auto guardArchiveRead(const std::string &path, const std::string &problem, F &&read) -> decltype(read())
    {
        try
        {
            return read();
        }
        catch (const avin::Error &)
        {
            throw;
        }
        catch (const c10::Error &e)
        {
            throw InputError(path, "", problem + ": " + firstLine(e.what_without_backtrace()));
        }
        catch (const std::bad_alloc &)
        {
            throw InputError(path, "", problem + ": a record claims more memory than is available");
        }
        catch (const std::exception &e)
        {
            throw InputError(path, "", problem + ": " + firstLine(e.what()));
        }
    }

    /** Writes / reads a network with its format tag and architecture into an archive. */
    void writeNetwork(torch::serialize::OutputArchive &archive, const Model::Impl &impl);
    /** Throws avin::InputError naming @p source. */
    std::shared_ptr<Model::Impl> readNetwork(torch::serialize::InputArchive &archive, const std::string &source,
                                             const NetworkConfig *expected);
}  // namespace avin::learning
