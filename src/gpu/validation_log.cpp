#include "gpu/validation_log.h"

#include <iostream>

namespace voltex {

void ValidationLog::report(const std::string& message) {
    std::lock_guard lock(mutex_);
    messages_.push_back(message);
    if (echo_) std::cerr << "voltex: Vulkan validation: " << message << "\n";
}

std::size_t ValidationLog::count() const {
    std::lock_guard lock(mutex_);
    return messages_.size();
}

std::vector<std::string> ValidationLog::messages() const {
    std::lock_guard lock(mutex_);
    return messages_;
}

}  // namespace voltex
