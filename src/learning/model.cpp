#include "avin/learning/model.h"

#include <fstream>
#include <limits>
#include <sstream>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/input_file.h"
#include "avin/learning/archive_check.h"
#include "model_impl.h"

namespace avin::learning
{
    namespace
    {
        constexpr const char *FORMAT_TAG = "avin-model-1";

        std::string describeText(const std::map<std::string, std::string> &d)
        {
            std::string s;
            for (const auto &[k, v] : d)
                s += (s.empty() ? "" : " ") + k + "=" + v;
            return s;
        }
        std::map<std::string, std::string> parseDescribeText(const std::string &s)
        {
            std::map<std::string, std::string> d;
            std::istringstream in(s);
            std::string tok;
            while (in >> tok)
            {
                const auto eq = tok.find('=');
                if (eq == std::string::npos)
                    throw InputError("model architecture", "", "malformed entry '" + tok + "'");
                d[tok.substr(0, eq)] = tok.substr(eq + 1);
            }
            return d;
        }

    }  // namespace

    /** The start heading per window as int64 [B] (SE(2) networks); undefined for the 2D ones,
     *  which ignore it. */
    torch::Tensor headingTensor(const NetworkConfig &config, data::WindowBatch &w, const torch::Device &device)
    {
        if (!config.isSE2())
            return {};
        if (w.heading.size() != static_cast<std::size_t>(w.batch))
            throw InputError("window batch", "heading",
                             "expected one start heading per window (" + std::to_string(w.batch) + "), got " +
                                 std::to_string(w.heading.size()));
        static_assert(sizeof(int) == 4, "WindowBatch::heading is read as int32");
        return torch::from_blob(w.heading.data(), {w.batch}, torch::kInt32).to(device, torch::kLong);
    }

    torch::Tensor occupancyTensor(data::WindowBatch &w, const torch::Device &device)
    {
        auto t = torch::from_blob(w.occupancy.data(), {w.batch, 1, w.size, w.size}, torch::kFloat32);
        return device.is_cpu() ? t : t.to(device);
    }
    torch::Tensor goalTensor(data::WindowBatch &w, const torch::Device &device)
    {
        auto t = torch::from_blob(w.goal.data(), {w.batch, 1, w.size, w.size}, torch::kFloat32);
        return device.is_cpu() ? t : t.to(device);
    }

    void writeNetwork(torch::serialize::OutputArchive &archive, const Model::Impl &impl)
    {
        archive.write("format", c10::IValue(std::string(FORMAT_TAG)));
        archive.write("architecture", c10::IValue(describeText(impl.config.describe())));
        torch::serialize::OutputArchive net;
        impl.net->save(net);
        archive.write("network", net);
    }

    std::shared_ptr<Model::Impl> readNetwork(torch::serialize::InputArchive &archive, const std::string &source,
                                             const NetworkConfig *expected)
    {
        c10::IValue tag, arch;
        if (!archive.try_read("format", tag) || !tag.isString() || tag.toStringRef() != FORMAT_TAG)
            throw InputError(source, "format", std::string("not an AVIN model (expected format '") + FORMAT_TAG + "')");
        if (!archive.try_read("architecture", arch) || !arch.isString())
            throw InputError(source, "architecture", "missing");
        NetworkConfig cfg;
        try
        {
            cfg = NetworkConfig::fromDescription(parseDescribeText(arch.toStringRef()));
        }
        catch (const InputError &e)
        {
            throw InputError(source, "architecture", e.what());
        }
        if (expected && cfg != *expected)
            throw InputError(source, "architecture",
                             "expected " + describeText(expected->describe()) + ", found " + describeText(cfg.describe()));
        auto impl = std::make_shared<Model::Impl>();
        impl->config = cfg;
        impl->net = makeNetwork(cfg);
        torch::serialize::InputArchive net;
        if (!archive.try_read("network", net))
            throw InputError(source, "network", "weights missing");
        try
        {
            impl->net->load(net);
        }
        catch (const c10::Error &e)
        {
            throw InputError(source, "network", std::string("weights do not match the architecture: ") + e.what_without_backtrace());
        }
        for (const auto &p : impl->net->parameters())
            if (!torch::isfinite(p).all().item<bool>())
                throw InputError(source, "network", "weights contain NaN or infinity");
        impl->net->eval();
        return impl;
    }

    Model Model::create(const NetworkConfig &config, std::uint64_t seed)
    {
        torch::manual_seed(seed);
        auto impl = std::make_shared<Impl>();
        impl->config = config;
        impl->net = makeNetwork(config);
        impl->net->eval();
        return Model(impl);
    }

    std::string firstLine(const std::string &text)
    {
        return printableText(text.substr(0, text.find('\n')), 300);
    }

    void openArchive(torch::serialize::InputArchive &archive, const std::string &path, const std::string &what)
    {
        // Checked before LibTorch parses it (LibTorch segfaults on some corrupt archives); LibTorch then
        // parses exactly the bytes that were checked (one read, no window for the file to change).
        const std::string bytes = readCheckedTorchArchive(path, what);
        guardArchiveRead(path, "not a readable " + what + " (corrupted or foreign)",
                         [&] { archive.load_from(bytes.data(), bytes.size()); });
    }

    Model Model::load(const std::string &path, const NetworkConfig *expected)
    {
        torch::serialize::InputArchive archive;
        openArchive(archive, path, "model file");
        return Model(guardArchiveRead(path, "corrupted model file", [&] { return readNetwork(archive, path, expected); }));
    }

    void Model::save(const std::string &path) const
    {
        torch::serialize::OutputArchive archive;
        writeNetwork(archive, *impl_);
        std::ostringstream bytes;
        archive.save_to(bytes);
        writeFileAtomic(path, bytes.str());
    }

    const NetworkConfig &Model::config() const
    {
        return impl_->config;
    }

    std::int64_t Model::parameterCount() const
    {
        return impl_->net->parameterCount();
    }

    void Model::setThreads(int threads)
    {
        torch::set_num_threads(std::max(1, threads));
    }

    void Model::logits(data::WindowBatch &w, std::vector<float> &out) const
    {
        c10::InferenceMode guard;
        auto l = impl_->net
                     ->forward(occupancyTensor(w, impl_->device), goalTensor(w, impl_->device),
                               headingTensor(impl_->config, w, impl_->device))
                     .to(torch::kCPU)
                     .contiguous();
        out.assign(l.data_ptr<float>(), l.data_ptr<float>() + l.numel());
    }

    void Model::act(data::WindowBatch &w, std::vector<int> &actions) const
    {
        c10::InferenceMode guard;
        auto l = impl_->net
                     ->forward(occupancyTensor(w, impl_->device), goalTensor(w, impl_->device),
                               headingTensor(impl_->config, w, impl_->device))
                     .to(torch::kCPU);
        if (!w.allowed.empty())
        {
            const std::int64_t B = l.size(0), A = l.size(1);
            if (w.allowed.size() != static_cast<std::size_t>(B * A))
                throw Error("Model::act: the action mask has " + std::to_string(w.allowed.size()) + " entries, " +
                            std::to_string(B) + " windows x " + std::to_string(A) + " actions need " +
                            std::to_string(B * A));
            auto allowed = torch::from_blob(w.allowed.data(), {B, A}, torch::kUInt8).to(torch::kBool);
            // A row that allows nothing stays unmasked: the caller's motion check then rejects the choice.
            allowed = allowed.logical_or(allowed.any(1, true).logical_not());
            l = l.masked_fill(allowed.logical_not(), -std::numeric_limits<float>::infinity());
        }
        auto a = l.argmax(1).to(torch::kInt32).contiguous();
        actions.assign(a.data_ptr<int>(), a.data_ptr<int>() + a.numel());
    }

    void Model::values(data::WindowBatch &w, ValueLevels &out) const
    {
        c10::InferenceMode guard;
        // AVIN-SE2: per level the max over orientations (the best heading at each cell).
        auto v = impl_->net
                     ->run(occupancyTensor(w, impl_->device), goalTensor(w, impl_->device),
                           headingTensor(impl_->config, w, impl_->device), nullptr)
                     .values;
        if (impl_->config.arch == NetworkConfig::Arch::HVIN && v.size(1) > 1)
            v = v.narrow(1, 0, 1);  // the finest level only
        v = v.to(torch::kCPU, torch::kFloat32).contiguous();
        out.batch = static_cast<int>(v.size(0));
        out.levels = static_cast<int>(v.size(1));
        out.side = static_cast<int>(v.size(2));
        out.windowSize = w.size;
        out.data.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
    }

    data::BatchPolicy Model::policy() const
    {
        auto impl = impl_;
        Model self(impl);
        return [self](data::WindowBatch &w, std::vector<int> &actions) { self.act(w, actions); };
    }

    double peakRssMiB()
    {
        std::ifstream in("/proc/self/status");
        std::string line;
        while (std::getline(in, line))
            if (line.rfind("VmHWM:", 0) == 0)
                return std::stod(line.substr(6)) / 1024.0;
        return 0.0;
    }
}  // namespace avin::learning
