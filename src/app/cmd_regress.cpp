// voltex regress SUITE.json [--junit F.xml] [--diff-dir DIR] [--update]: every case of a
// regression suite rendered and compared with its golden image, a summary table, and a
// JUnit report for CI.
//
// Exit status: 0 every case passed (or was updated), 1 any case failed or had an error, 2
// the suite itself could not be run (unreadable suite file, bad option, no Vulkan device).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/image_check.h"
#include "app/regress_run.h"
#include "app/regress_suite.h"
#include "util/error.h"
#include "util/junit_xml.h"

namespace voltex {
namespace {

std::string pad(std::string s, std::size_t width) {
    if (s.size() < width) s.append(width - s.size(), ' ');
    return s;
}

std::string format(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), f, v);
    return buf;
}

void print_table(const std::vector<CaseResult>& results) {
    std::size_t name_width = 4;
    for (const auto& r : results) name_width = std::max(name_width, r.c->name.size());
    std::cout << pad("case", name_width) << "  verdict  " << pad("PSNR", 10) << pad("max", 6) << pad("over", 10)
              << "time\n";
    for (const auto& r : results) {
        std::string psnr = "-", max = "-", over = "-";
        if (r.verdict && r.verdict->same_size) {
            psnr = psnr_text(r.verdict->diff.psnr);
            max = format("%.0f", r.verdict->diff.max_abs);
            over = std::to_string(r.verdict->diff.pixels_over_tolerance);
        }
        std::cout << pad(r.c->name, name_width) << "  " << pad(outcome_word(r.outcome), 9) << pad(psnr, 10)
                  << pad(max, 6) << pad(over, 10) << format("%.2f s", r.seconds) << "\n";
    }
}

JunitCase junit_case(const CaseResult& r, const Suite& suite) {
    JunitCase j;
    j.name = r.c->name;
    j.classname = "voltex.regress." + suite.name;
    j.seconds = r.seconds;
    std::string details = "scene: " + r.c->scene + "\ngolden: " + r.c->golden + "\n";
    if (r.verdict) details += verdict_details(*r.verdict);
    if (r.bricks) details += "bricks: " + std::to_string(r.bricks) + ", from the cache: " + std::to_string(r.cache_hits) + "\n";
    for (const auto& w : r.written) details += "wrote: " + w + "\n";
    switch (r.outcome) {
    case CaseResult::Outcome::Pass:
    case CaseResult::Outcome::Updated:
        j.system_out = r.message + "\n" + details;
        break;
    case CaseResult::Outcome::Fail:
        j.outcome = JunitCase::Outcome::Failed;
        j.message = r.message;
        j.details = details;
        break;
    case CaseResult::Outcome::Error:
        j.outcome = JunitCase::Outcome::Error;
        j.message = r.message;
        j.details = details;
        break;
    }
    return j;
}

int regress(const CommandArgs& argv) {
    Args args(argv, {"--update", "--validation", "--quiet"});
    RegressSettings settings;
    settings.update = args.flag("--update");
    settings.diff_dir = args.value("--diff-dir").value_or("");
    settings.cache_dir = args.value("--cache").value_or("");
    if (auto a = args.count("--amplify", 1, 255)) settings.amplify = int(*a);
    auto junit = args.value("--junit");
    const unsigned threads = args.count("--threads", 1, 1024).value_or(0);
    ContextOptions co;
    co.validation = args.flag("--validation");
    co.device = args.value("--device").value_or("");
    const bool quiet = args.flag("--quiet");
    args.finish();
    const auto files = args.positionals();
    if (files.size() != 1) throw Error("regress: needs one suite file, SUITE.json (see docs/ci.md)");
    const Suite suite = load_suite(files[0]);

    const auto t0 = std::chrono::steady_clock::now();
    const std::string timestamp = junit_timestamp_now();
    WorkerPool pool(threads);
    VulkanContext ctx(co);
    std::vector<CaseResult> results;
    for (const auto& c : suite.cases) {
        results.push_back(run_case(c, ctx, pool, settings));
        const CaseResult& r = results.back();
        if (!quiet || r.outcome == CaseResult::Outcome::Fail || r.outcome == CaseResult::Outcome::Error)
            std::cout << "voltex regress: " << outcome_word(r.outcome) << " " << c.name << ": " << r.message << "\n";
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::size_t passed = 0, updated = 0, failed = 0, errors = 0, bricks = 0, cache_hits = 0;
    for (const auto& r : results) {
        passed += r.outcome == CaseResult::Outcome::Pass;
        updated += r.outcome == CaseResult::Outcome::Updated;
        failed += r.outcome == CaseResult::Outcome::Fail;
        errors += r.outcome == CaseResult::Outcome::Error;
        bricks += r.bricks;
        cache_hits += r.cache_hits;
    }
    if (!quiet) print_table(results);
    if (junit) {
        JunitSuite report{suite.name, timestamp, seconds, {}};
        for (const auto& r : results) report.cases.push_back(junit_case(r, suite));
        write_junit_xml(*junit, report);
    }
    std::cout << "voltex regress: " << suite.path << ": " << results.size() << " case(s), " << passed << " passed, ";
    if (settings.update) std::cout << updated << " updated, ";
    std::cout << failed << " failed, " << errors << " error(s) in " << format("%.1f s", seconds) << " on "
              << ctx.device_name();
    if (!settings.cache_dir.empty())
        std::cout << "; " << cache_hits << " of " << bricks << " brick(s) from the cache " << settings.cache_dir;
    if (junit) std::cout << "; JUnit report " << *junit;
    std::cout << "\n";
    return failed + errors == 0 ? 0 : 1;
}

}  // namespace

// Errors that stop the whole suite are 2, so that 1 always means "a case did not pass".
int cmd_regress(const CommandArgs& argv) {
    try {
        return regress(argv);
    } catch (const Error& e) {
        std::cerr << "voltex: " << e.what() << "\n";
        return 2;
    }
}

}  // namespace voltex
