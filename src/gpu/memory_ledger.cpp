#include "gpu/memory_ledger.h"

#include <algorithm>

namespace voltex {

const char* memory_kind_name(MemoryKind k) {
    switch (k) {
        case MemoryKind::VolumeTexture: return "volume texture";
        case MemoryKind::RenderTarget: return "render target";
        case MemoryKind::Staging: return "staging";
        case MemoryKind::Geometry: return "slice geometry";
        case MemoryKind::Readback: return "readback";
        case MemoryKind::TfTable: return "tf-table";
        case MemoryKind::Other: return "other";
    }
    return "?";
}

uint64_t MemoryLedger::add(std::string purpose, MemoryKind kind, uint64_t bytes, uint32_t heap) {
    std::lock_guard lock(mutex_);
    uint64_t id = next_id_++;
    entries_[id] = {id, std::move(purpose), kind, bytes, heap};
    current_ += bytes;
    peak_ = std::max(peak_, current_);
    return id;
}

void MemoryLedger::remove(uint64_t id) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(id);
    if (it == entries_.end()) return;
    current_ -= it->second.bytes;
    entries_.erase(it);
}

std::vector<LedgerEntry> MemoryLedger::entries() const {
    std::lock_guard lock(mutex_);
    std::vector<LedgerEntry> out;
    for (auto& [id, e] : entries_) out.push_back(e);
    return out;
}

uint64_t MemoryLedger::total() const {
    std::lock_guard lock(mutex_);
    return current_;
}

uint64_t MemoryLedger::total(MemoryKind kind) const {
    std::lock_guard lock(mutex_);
    uint64_t t = 0;
    for (auto& [id, e] : entries_)
        if (e.kind == kind) t += e.bytes;
    return t;
}

}  // namespace voltex
