#include "util/junit_xml.h"

#include <cstdint>
#include <cstdio>
#include <ctime>
#include <span>

#include "util/atomic_file.h"

namespace voltex {
namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD in UTF-8

// Length of the well-formed UTF-8 sequence at s[i] that XML 1.0 allows as a character, or
// 0. Overlong forms, surrogates and U+FFFE/U+FFFF are refused as XML parsers refuse them.
std::size_t xml_char_length(std::string_view s, std::size_t i) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char b = byte(i);
    if (b < 0x80) return (b >= 0x20 || b == '\t' || b == '\n' || b == '\r') ? 1 : 0;
    std::size_t n = b >= 0xF0 ? 4 : b >= 0xE0 ? 3 : b >= 0xC2 ? 2 : 0;
    if (n == 0 || b > 0xF4 || i + n > s.size()) return 0;
    uint32_t cp = b & (0xFF >> (n + 1));
    for (std::size_t k = 1; k < n; ++k) {
        if ((byte(i + k) & 0xC0) != 0x80) return 0;
        cp = cp << 6 | (byte(i + k) & 0x3F);
    }
    const uint32_t min = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF) || cp == 0xFFFE || cp == 0xFFFF) return 0;
    return n;
}

std::string seconds_text(double s) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.3f", s < 0 ? 0.0 : s);
    return buf;
}

std::string attr(const char* name, std::string_view value) {
    return std::string(" ") + name + "=\"" + xml_escape(value, true) + "\"";
}

const char* outcome_element(JunitCase::Outcome o) {
    switch (o) {
    case JunitCase::Outcome::Failed: return "failure";
    case JunitCase::Outcome::Error: return "error";
    case JunitCase::Outcome::Skipped: return "skipped";
    case JunitCase::Outcome::Passed: break;
    }
    return nullptr;
}

}  // namespace

std::string xml_escape(std::string_view text, bool attribute) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t n = xml_char_length(text, i);
        if (n == 0) {
            out += kReplacement;
            ++i;
            continue;
        }
        if (n > 1) {
            out.append(text.substr(i, n));
            i += n;
            continue;
        }
        const char c = text[i++];
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;  // "]]>" is not allowed in content either
        case '"': out += attribute ? "&quot;" : "\""; break;
        case '\'': out += attribute ? "&apos;" : "'"; break;
        case '\n': out += attribute ? "&#10;" : "\n"; break;
        case '\r': out += "&#13;"; break;  // a raw CR would be normalised away by the parser
        case '\t': out += attribute ? "&#9;" : "\t"; break;
        default: out += c;
        }
    }
    return out;
}

std::string junit_xml(const JunitSuite& suite) {
    std::size_t failures = 0, errors = 0, skipped = 0;
    for (const auto& c : suite.cases) {
        failures += c.outcome == JunitCase::Outcome::Failed;
        errors += c.outcome == JunitCase::Outcome::Error;
        skipped += c.outcome == JunitCase::Outcome::Skipped;
    }
    const std::string counts = attr("tests", std::to_string(suite.cases.size())) +
                               attr("failures", std::to_string(failures)) + attr("errors", std::to_string(errors));
    std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += "<testsuites" + attr("name", suite.name) + counts + attr("time", seconds_text(suite.seconds)) + ">\n";
    x += "  <testsuite" + attr("name", suite.name) + counts + attr("skipped", std::to_string(skipped)) +
         attr("time", seconds_text(suite.seconds));
    if (!suite.timestamp.empty()) x += attr("timestamp", suite.timestamp);
    x += ">\n";
    for (const auto& c : suite.cases) {
        x += "    <testcase" + attr("name", c.name) + attr("classname", c.classname) +
             attr("time", seconds_text(c.seconds));
        const char* element = outcome_element(c.outcome);
        if (!element && c.system_out.empty()) {
            x += "/>\n";
            continue;
        }
        x += ">\n";
        if (element) {
            const std::string name = element;
            x += "      <" + name + attr("message", c.message);
            if (c.details.empty()) {
                x += "/>\n";
            } else {
                x += '>';
                x += xml_escape(c.details, false);
                x += "</" + name + ">\n";
            }
        }
        if (!c.system_out.empty()) x += "      <system-out>" + xml_escape(c.system_out, false) + "</system-out>\n";
        x += "    </testcase>\n";
    }
    x += "  </testsuite>\n</testsuites>\n";
    return x;
}

std::string junit_timestamp_now() {
    std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    char buf[32];
    std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &local);
    return buf;
}

void write_junit_xml(const std::string& path, const JunitSuite& suite) {
    const std::string text = junit_xml(suite);
    write_file_atomically(path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace voltex
