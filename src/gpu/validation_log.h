// The messages the Khronos validation layer reports for one context, kept so that tests
// can fail on any of them. Shared (std::shared_ptr) so that messages reported while the
// device is destroyed, such as objects left alive at vkDestroyDevice, can still be read
// after the context is gone.
#pragma once
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

namespace voltex {

class ValidationLog {
public:
    // `echo`: also print each message to stderr as it arrives.
    explicit ValidationLog(bool echo = true) : echo_(echo) {}

    void report(const std::string& message);
    std::size_t count() const;
    std::vector<std::string> messages() const;

private:
    bool echo_;
    mutable std::mutex mutex_;
    std::vector<std::string> messages_;
};

}  // namespace voltex
