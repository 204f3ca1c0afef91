// A test hook that makes the Nth device allocation, staging upload or queue submission of a
// context fail as the driver would (VK_ERROR_OUT_OF_DEVICE_MEMORY, VK_ERROR_DEVICE_LOST), so
// that tests can walk every failure point of a render and check that each one ends cleanly:
// one error line, no leaked object, no validation message, no output replaced.
//
// Set by ContextOptions::faults, or for a whole process by the environment:
//   VOLTEX_FAULT=allocation=3          the third allocation fails
//   VOLTEX_FAULT=upload=1,submission=2 the first upload and the second submission fail
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace voltex {

enum class FaultPoint { Allocation, Upload, Submission };
inline constexpr std::size_t kFaultPointCount = 3;

const char* fault_point_name(FaultPoint p);

// Which call at each point fails, counting from 1; 0: none.
struct FaultPlan {
    std::array<uint64_t, kFaultPointCount> nth{0, 0, 0};

    uint64_t& at(FaultPoint p) { return nth[std::size_t(p)]; }
    uint64_t at(FaultPoint p) const { return nth[std::size_t(p)]; }
};

// "allocation=3,upload=1": throws voltex::Error naming `source` on anything else.
FaultPlan parse_fault_plan(const std::string& text, const std::string& source);

// The plan from VOLTEX_FAULT, or an empty plan when it is unset.
FaultPlan fault_plan_from_environment();

// Counts the calls at each point (thread-safe) and says which one is to fail.
class FaultInjector {
public:
    explicit FaultInjector(FaultPlan plan = {}) : plan_(plan) {}

    // Counts one call at `p`; true when it is the one the plan fails.
    bool should_fail(FaultPoint p);
    // Calls counted at `p` so far, failed ones included.
    uint64_t calls(FaultPoint p) const { return counts_[std::size_t(p)].load(); }

private:
    FaultPlan plan_;
    std::array<std::atomic<uint64_t>, kFaultPointCount> counts_{};
};

}  // namespace voltex
