#include "gpu/fault_injection.h"

#include <charconv>
#include <cstdlib>

#include "util/error.h"

namespace voltex {

const char* fault_point_name(FaultPoint p) {
    switch (p) {
    case FaultPoint::Allocation: return "allocation";
    case FaultPoint::Upload: return "upload";
    case FaultPoint::Submission: return "submission";
    }
    return "?";
}

FaultPlan parse_fault_plan(const std::string& text, const std::string& source) {
    FaultPlan plan;
    std::size_t begin = 0;
    while (begin < text.size()) {
        std::size_t end = text.find(',', begin);
        if (end == std::string::npos) end = text.size();
        const std::string item = text.substr(begin, end - begin);
        const std::size_t eq = item.find('=');
        bool known = false;
        if (eq != std::string::npos) {
            const std::string name = item.substr(0, eq), count = item.substr(eq + 1);
            for (FaultPoint p : {FaultPoint::Allocation, FaultPoint::Upload, FaultPoint::Submission}) {
                if (name != fault_point_name(p)) continue;
                uint64_t n = 0;
                auto [ptr, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
                if (ec != std::errc() || ptr != count.data() + count.size() || n == 0)
                    throw Error(source + ": '" + item + "': the count must be a whole number from 1");
                plan.at(p) = n;
                known = true;
            }
        }
        if (!known)
            throw Error(source + ": '" + item + "' is not allocation=N, upload=N or submission=N");
        begin = end + 1;
    }
    return plan;
}

FaultPlan fault_plan_from_environment() {
    const char* v = std::getenv("VOLTEX_FAULT");
    return v && *v ? parse_fault_plan(v, "VOLTEX_FAULT") : FaultPlan{};
}

bool FaultInjector::should_fail(FaultPoint p) {
    const uint64_t n = ++counts_[std::size_t(p)];
    return plan_.at(p) != 0 && n == plan_.at(p);
}

}  // namespace voltex
