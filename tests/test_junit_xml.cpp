// JUnit reports: escaping, and a document Python's parser reads back whatever the case
// names and messages hold.
#include <string>

#include <gtest/gtest.h>

#include "test_support.h"
#include "util/junit_xml.h"

using namespace voltex;
using namespace voltex::test;

TEST(JunitXml, EscapesMarkupControlCharactersAndBadUtf8) {
    EXPECT_EQ(xml_escape("a<b>&\"c\"'", false), "a&lt;b&gt;&amp;\"c\"'");
    EXPECT_EQ(xml_escape("a<b>&\"c\"'", true), "a&lt;b&gt;&amp;&quot;c&quot;&apos;");
    EXPECT_EQ(xml_escape("line\nbreak", true), "line&#10;break");
    EXPECT_EQ(xml_escape("line\nbreak", false), "line\nbreak");
    EXPECT_EQ(xml_escape(std::string("nul\0bell\a", 9), false), "nul\xEF\xBF\xBD" "bell\xEF\xBF\xBD");
    EXPECT_EQ(xml_escape("caf\xC3\xA9 \xE2\x9C\x93", false), "caf\xC3\xA9 \xE2\x9C\x93");  // UTF-8 kept
    EXPECT_EQ(xml_escape("bad \xC3 end", false), "bad \xEF\xBF\xBD end");               // cut sequence
    EXPECT_EQ(xml_escape("\xC0\xAF", false), "\xEF\xBF\xBD\xEF\xBF\xBD");               // overlong '/'
    EXPECT_EQ(xml_escape("\xED\xA0\x80", false), "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD");  // a surrogate
}

TEST(JunitXml, CountsComeFromTheCases) {
    JunitSuite s{"s", "", 2, {}};
    s.cases.push_back({"a", "c", 1, JunitCase::Outcome::Passed, "", "", ""});
    s.cases.push_back({"b", "c", 1, JunitCase::Outcome::Skipped, "not run", "", ""});
    const std::string x = junit_xml(s);
    EXPECT_NE(x.find(R"(<testsuite name="s" tests="2" failures="0" errors="0" skipped="1" time="2.000">)"),
              std::string::npos) << x;
    EXPECT_NE(x.find(R"(<testcase name="a" classname="c" time="1.000"/>)"), std::string::npos) << x;
    EXPECT_NE(x.find(R"(<skipped message="not run"/>)"), std::string::npos) << x;
    EXPECT_EQ(x.find("timestamp"), std::string::npos) << x;
}

// Whatever goes in, Python's parser reads back the same text and the right counts.
TEST(JunitXml, PythonReadsHostileNamesBack) {
    VOLTEX_REQUIRE(have_python(), kPython);
    JunitSuite s{"suite <&> \"x\"", "2024-01-02T03:04:05", 1.5, {}};
    JunitCase pass{"plain", "voltex.regress.x", 0.5, JunitCase::Outcome::Passed, "", "", "out ]]> & <tag>"};
    JunitCase fail{"a<b & \"c\" 'd'", "voltex.regress.x", 1, JunitCase::Outcome::Failed, "msg <&>\n\"two\"", "body\n<x/>", ""};
    JunitCase error{"err", "voltex.regress.x", 0, JunitCase::Outcome::Error, std::string("ctl\x01", 4), "", ""};
    s.cases = {pass, fail, error};
    const std::string path = output_dir() + "/hostile.xml";
    write_junit_xml(path, s);
    CommandRun r = read_junit_with_python(path);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "tests=3 failures=1 errors=1 cases=3\n"
                     "failure: a<b & \"c\" 'd' | msg <&>\n\"two\"\n"
                     "error: err | ctl\xEF\xBF\xBD\n");
}
