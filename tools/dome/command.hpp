// Subcommands of the `dome` program register themselves here, one file each,
// so that adding a command touches no shared file.
//
// Exit codes: 0 success, 1 bad input (files, arguments), 2 internal failure.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dome/engine/error.hpp"

namespace dome::cli {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitInternal = 2;

using Args = std::vector<std::string>;
using CommandFn = int (*)(const Args& args);

struct Command {
  std::string summary;  // one line for `dome help`
  std::string usage;    // full usage text
  CommandFn run;
};

std::map<std::string, Command>& registry();

struct Register {
  Register(const std::string& name, Command command) { registry()[name] = std::move(command); }
};

// A non-negative integer argument (at most 10^8); dome::Error naming `what`
// otherwise.
int to_int(const std::string& s, const char* what);

// Small argument helpers: "--key value" options and flags.
class ArgParser {
 public:
  ArgParser(const Args& args, const std::string& usage);
  // Returns the option's value or `fallback`; marks it used.
  std::string option(const std::string& key, const std::string& fallback = "");
  bool has(const std::string& key);  // flag or option present
  std::vector<std::string> positional();
  // Throws dome::Error for options that were given but never asked for.
  void finish();
  const std::string& usage() const { return usage_; }

 private:
  Args args_;
  std::string usage_;
  std::vector<bool> used_;
};

}  // namespace dome::cli
