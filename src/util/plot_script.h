// Every `--plot` PNG is drawn by scripts/plot.py (matplotlib) from the CSV the command writes,
// so voltex carries no plotting code of its own.
//
// The script is found like the assets (util/assets.h): $VOLTEX_SCRIPTS, then beside the
// executable (../scripts, ../../scripts for a build folder inside the source tree), then the
// source tree the binary was built from. It runs under /usr/bin/python3 where that exists
// (Debian's, which sees python3-matplotlib; a `python3` first on PATH may be another one),
// else the `python3` on PATH.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace voltex {

std::string scripts_dir();

// Runs `plot.py KIND CSV PNG EXTRA_ARGS...`. The script writes PNG whole or not at all. Throws
// voltex::Error "PNG: ..." with the cause in one line when the script is missing, Python or
// matplotlib cannot run, or the script fails (e.g. a column missing from CSV).
void run_plot_script(const std::string& kind, const std::string& csv, const std::string& png,
                     const std::vector<std::string>& extra_args);

// The CSV file a plot is drawn from: the command's own --csv file when it wrote one, else
// `text` in a temporary file beside `png`, removed again when this goes out of scope.
class PlotCsv {
public:
    PlotCsv(const std::optional<std::string>& csv_path, const std::string& png, const std::string& text);
    ~PlotCsv();
    PlotCsv(const PlotCsv&) = delete;
    PlotCsv& operator=(const PlotCsv&) = delete;
    const std::string& path() const { return path_; }

private:
    std::string path_;
    bool temporary_ = false;
};

}  // namespace voltex
