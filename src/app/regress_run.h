// Running one case of a regression suite: render its scene, compare with its golden image,
// and keep what a report needs. Every case of a run shares one Vulkan context and one
// worker pool, as `voltex regress` would otherwise spend most of its time starting up.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "app/regress_suite.h"
#include "gpu/vulkan_context.h"
#include "util/image_verdict.h"
#include "util/worker_pool.h"

namespace voltex {

struct RegressSettings {
    std::string cache_dir;  // --cache: encoded textures, shared by every case
    std::string diff_dir;   // --diff-dir: diff and actual images of failed cases; empty: none
    bool update = false;    // --update: rewrite every golden image instead of comparing
    int amplify = 8;        // diff-image gain
};

struct CaseResult {
    enum class Outcome { Pass, Fail, Error, Updated };
    const SuiteCase* c = nullptr;
    Outcome outcome = Outcome::Error;
    std::optional<ImageVerdict> verdict;  // when the case rendered and was compared
    std::string message;                  // one line: the verdict summary or the error
    std::vector<std::string> written;     // images written: updated golden, diff, actual
    // Bricks encoded and how many of them came from --cache: shows in a CI log whether the
    // cache is doing anything (a fresh checkout's file times defeat it; docs/ci.md).
    std::size_t bricks = 0, cache_hits = 0;
    double seconds = 0;
};

const char* outcome_word(CaseResult::Outcome o);  // "PASS", "FAIL", "ERROR", "UPDATED"

// Never throws a voltex::Error: a case that cannot be read, rendered or compared is an
// Error outcome with the message, so the suite goes on with the next case.
CaseResult run_case(const SuiteCase& c, VulkanContext& ctx, WorkerPool& pool, const RegressSettings& settings);

}  // namespace voltex
