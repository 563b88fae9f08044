// loopfield C ABI / Python — samplers for a field sampled from many threads at once.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "loopfield/field.hpp"

namespace loopfield::bridge {

/// A Sampler is single-threaded and keeps a cache, so each sampling call leases one from
/// the pool (making one if none is idle) and gives it back: every thread sampling at the
/// same moment has its own cache, and caches stay warm from call to call.
class SamplerPool {
public:
    SamplerPool(std::shared_ptr<const Field> field, const SamplerOptions& options);

    const std::shared_ptr<const Field>& field() const { return field_; }
    const SamplerOptions& options() const { return options_; }

    class Lease {
    public:
        explicit Lease(SamplerPool& pool);
        ~Lease();
        Lease(const Lease&) = delete;
        Lease& operator=(const Lease&) = delete;
        Sampler* operator->() { return sampler_.get(); }

    private:
        SamplerPool& pool_;
        std::unique_ptr<Sampler> sampler_;
    };

private:
    std::shared_ptr<const Field> field_;
    SamplerOptions options_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<Sampler>> idle_;
};

}  // namespace loopfield::bridge
