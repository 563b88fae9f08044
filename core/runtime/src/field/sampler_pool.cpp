#include "loopfield/error.hpp"
#include "loopfield/sampler.hpp"

namespace loopfield {

SamplerPool::SamplerPool(std::shared_ptr<const Field> field, const SamplerOptions& options)
    : field_(std::move(field)), options_(options) {
    if (!field_) throw Error("sampler pool: null field");
}

SamplerPool::Lease::Lease(SamplerPool& pool) : pool_(pool) {
    {
        std::lock_guard<std::mutex> lock(pool_.mutex_);
        if (!pool_.idle_.empty()) {
            sampler_ = std::move(pool_.idle_.back());
            pool_.idle_.pop_back();
        }
    }
    if (!sampler_) sampler_ = std::make_unique<Sampler>(pool_.field_, pool_.options_);
}

SamplerPool::Lease::~Lease() {
    std::lock_guard<std::mutex> lock(pool_.mutex_);
    try {
        pool_.idle_.push_back(std::move(sampler_));
    } catch (...) {
        // No memory to keep it: the sampler is simply freed.
    }
}

}  // namespace loopfield
