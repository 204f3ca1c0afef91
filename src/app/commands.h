// The subcommands of the voltex executable. Each takes the arguments after its name and
// returns the process exit status; errors are thrown as voltex::Error.
#pragma once
#include <string>
#include <vector>

namespace voltex {

using CommandArgs = std::vector<std::string>;

int cmd_render(const CommandArgs& args);
int cmd_info(const CommandArgs& args);
int cmd_memory(const CommandArgs& args);
int cmd_bench(const CommandArgs& args);
int cmd_tradeoff(const CommandArgs& args);
int cmd_compress(const CommandArgs& args);
int cmd_view(const CommandArgs& args);
int cmd_compare(const CommandArgs& args);
int cmd_regress(const CommandArgs& args);

}  // namespace voltex
