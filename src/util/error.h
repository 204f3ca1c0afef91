// voltex::Error: the one exception type the library throws for problems a user can fix
// (bad files, bad options, scenes that do not fit). Its message is a single line that names
// the file or option and the problem, so the command-line app can print it as is.
#pragma once
#include <stdexcept>
#include <string>

namespace voltex {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// "PATH: what is wrong" — the house format for file errors.
inline Error file_error(const std::string& path, const std::string& what) {
    return Error(path + ": " + what);
}

}  // namespace voltex
