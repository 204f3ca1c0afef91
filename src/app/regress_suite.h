// A regression suite file (`voltex regress SUITE.json`): scenes with their golden images and
// tolerances. The format is documented in docs/ci.md.
//
// Loading checks the file's structure only — fields, types, tolerance ranges — so a typo
// stops the run before anything renders. Whether a case's scene and options make a picture
// is found out when it renders, where a failure is that case's error, not the suite's.
#pragma once
#include <string>
#include <vector>

#include "util/image_verdict.h"

namespace voltex {

struct SuiteCase {
    std::string name;
    std::string scene;   // path, resolved against the suite file's folder
    std::string golden;  // path, resolved the same way
    ImageTolerance tolerance;
    // Render overrides as the command-line options they stand for ("--width", "256");
    // a boolean option is the option alone. Applied with the shared scene options.
    std::vector<std::string> options;
};

struct Suite {
    std::string path;
    std::string name;  // "name" in the file, or the file name without .json
    std::vector<SuiteCase> cases;
};

// Throws voltex::Error("PATH: cases[0].golden: ...") naming the field.
Suite parse_suite(const std::string& json_text, const std::string& path);
Suite load_suite(const std::string& path);

// The case called `name`; throws voltex::Error naming the suite if there is none.
const SuiteCase& find_case(const Suite& suite, const std::string& name);

}  // namespace voltex
