// What every benchmark table states about how it was measured (docs/architecture.md, section 7), and
// small helpers the bench commands share.
#pragma once
#include <string>
#include <vector>

namespace voltex {

// "CPU: ..., N hardware threads; compiler: g++ 12.2.0; flags: Release: -O3 -DNDEBUG".
std::string machine_description();

double median(std::vector<double> v);

// "1,2,4": thread counts from 1 to 1024; throws voltex::Error naming --threads otherwise.
std::vector<unsigned> parse_threads(const std::string& s);

// "F.png" -> "F-suffix.png"
std::string with_suffix(const std::string& path, const std::string& suffix);

}  // namespace voltex
