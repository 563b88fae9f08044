// Field's private state: a validated asset image and the layout derived from it.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "../asset/format.hpp"
#include "../codec/unit_codec.hpp"
#include "../parallel.hpp"
#include "loopfield/field.hpp"

namespace loopfield {

struct Field::Impl {
    std::vector<std::uint8_t> owned;  // the image, when the Field owns it
    void* mapping = nullptr;          // the image, when memory-mapped
    std::size_t mapping_size = 0;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    std::string source;  // names the asset in messages

    detail::AssetHeader header;
    detail::UnitLayout layout;
    std::string provenance;
    const std::uint8_t* table = nullptr;
    const std::uint8_t* payload = nullptr;
    // Units whose checksum has passed: checked on first decode only, since the image never
    // changes under a Field (immutable, mapped read-only or borrowed unchanged by contract).
    std::unique_ptr<std::atomic<bool>[]> checked;
    // The threads decode_frame last asked for, kept for the next call (made on first use).
    mutable std::mutex decode_pool_mutex;
    mutable std::shared_ptr<detail::ThreadPool> decode_pool;
    std::shared_ptr<detail::ThreadPool> decode_threads(int threads) const;

    ~Impl();
    /// Parses and validates `data`/`size` (already set) and fills the rest.
    void attach(bool check_units);
    detail::UnitEntry unit(std::size_t u) const {
        return detail::read_unit_entry(table + u * detail::unit_entry_bytes);
    }
    /// Decodes unit u into out with `layout`; checks the unit's checksum on its first decode.
    /// `kept` (see KeptDetails) is emptied first if it belonged to another unit.
    void decode(std::size_t u, float* out, const detail::OutLayout& layout, int only_frame,
                detail::KeptDetails* kept = nullptr) const;
    /// Field::decode_frame on `pool` (null: on this thread), with `kept` (null, or one per brick)
    /// serving frames between calls.
    void decode_frame(int k, float* out, detail::ThreadPool* pool, detail::KeptDetails* kept) const;
};

}  // namespace loopfield
