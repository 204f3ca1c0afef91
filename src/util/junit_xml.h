// JUnit XML reports, the test-result format CI systems read (GitLab, Jenkins, GitHub
// Actions' test reporters): <testsuites><testsuite><testcase> with <failure> or <error>.
//
// Any text can go in — case names and messages come from users' file names and from error
// messages — and the document stays well-formed: markup characters are escaped, and bytes
// XML 1.0 cannot hold at all (control characters, invalid UTF-8) become U+FFFD.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace voltex {

struct JunitCase {
    enum class Outcome { Passed, Failed, Error, Skipped };
    std::string name, classname;
    double seconds = 0;
    Outcome outcome = Outcome::Passed;
    std::string message;     // one line: the message attribute of <failure>, <error>, <skipped>
    std::string details;     // the element's text: metrics, paths, what to do
    std::string system_out;  // <system-out>, for passed cases too; empty: none
};

struct JunitSuite {
    std::string name;
    std::string timestamp;  // ISO 8601 without a zone, as the JUnit schema has it; empty: none
    double seconds = 0;     // wall time of the whole run
    std::vector<JunitCase> cases;
};

// The whole document; counts (tests, failures, errors, skipped) are taken from the cases.
std::string junit_xml(const JunitSuite& suite);

// Text escaped for XML element content, or with `attribute` also quotes and line breaks
// (which an attribute would otherwise fold into spaces).
std::string xml_escape(std::string_view text, bool attribute);

// The local time now in the form JunitSuite::timestamp wants.
std::string junit_timestamp_now();

// Writes junit_xml(suite) to `path` atomically.
void write_junit_xml(const std::string& path, const JunitSuite& suite);

}  // namespace voltex
