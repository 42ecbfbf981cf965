// RunJsonCommand: the common tail of a subcommand whose result is one JSON object: parse
// the flags, run, print the object, and write it to --json when given. Exit codes: 2 for
// bad flags, 1 when the run or the write fails (the error names the command), 0 otherwise.
//
// Thread-safety: call from main's thread; `run` runs on it.
#ifndef FEDEC_TOOLS_FEDEC_JSON_COMMAND_H_
#define FEDEC_TOOLS_FEDEC_JSON_COMMAND_H_

#include <functional>
#include <string>

#include "common/base/config.h"
#include "common/base/statusor.h"
#include "nlohmann/json.hpp"

namespace fedec::tools {

// `json_path` is the variable the schema's --json flag writes; it is read after parsing.
int RunJsonCommand(const char* command, base::ConfigSchema& schema, int argc, char** argv,
                   const std::string* json_path,
                   const std::function<StatusOr<nlohmann::json>()>& run);

}  // namespace fedec::tools

#endif  // FEDEC_TOOLS_FEDEC_JSON_COMMAND_H_
