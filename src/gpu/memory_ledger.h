// MemoryLedger: the one place every device allocation is recorded, with its size (from
// VkMemoryRequirements) and what it is for. `voltex memory`, --stats and the budget check all
// read it, so reported bytes are the bytes the driver was asked for.
#pragma once
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace voltex {

enum class MemoryKind { VolumeTexture, RenderTarget, Staging, Geometry, Readback, TfTable, Other };
const char* memory_kind_name(MemoryKind k);

struct LedgerEntry {
    uint64_t id;
    std::string purpose;  // e.g. "volume 0 'ct_head' brick 3 (bc3)"
    MemoryKind kind;
    uint64_t bytes;
    uint32_t heap;
};

class MemoryLedger {
public:
    uint64_t add(std::string purpose, MemoryKind kind, uint64_t bytes, uint32_t heap);
    void remove(uint64_t id);

    std::vector<LedgerEntry> entries() const;
    uint64_t total() const;
    uint64_t total(MemoryKind kind) const;
    uint64_t peak() const { return peak_; }

private:
    mutable std::mutex mutex_;
    std::map<uint64_t, LedgerEntry> entries_;
    uint64_t next_id_ = 1;
    uint64_t current_ = 0, peak_ = 0;
};

}  // namespace voltex
