// dome: the command-line front end. `dome help` lists the subcommands.
#include <cstdio>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "dome/engine/error.hpp"

namespace dome::cli {

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> commands;
  return commands;
}

int to_int(const std::string& s, const char* what) {
  try {
    size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size() && v >= 0 && v <= 100000000L) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  throw Error(std::string(what) + ": '" + s + "' is not a non-negative integer");
}

ArgParser::ArgParser(const Args& args, const std::string& usage)
    : args_(args), usage_(usage), used_(args.size(), false) {}

std::string ArgParser::option(const std::string& key, const std::string& fallback) {
  for (size_t i = 0; i < args_.size(); ++i)
    if (args_[i] == key) {
      if (i + 1 >= args_.size()) throw Error("option " + key + " needs a value\n" + usage_);
      used_[i] = used_[i + 1] = true;
      return args_[i + 1];
    }
  return fallback;
}

bool ArgParser::has(const std::string& key) {
  for (size_t i = 0; i < args_.size(); ++i)
    if (args_[i] == key) {
      used_[i] = true;
      return true;
    }
  return false;
}

std::vector<std::string> ArgParser::positional() {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i)
    if (!used_[i] && (args_[i].empty() || args_[i][0] != '-' || args_[i] == "-")) {
      used_[i] = true;
      out.push_back(args_[i]);
    }
  return out;
}

void ArgParser::finish() {
  for (size_t i = 0; i < args_.size(); ++i)
    if (!used_[i]) throw Error("unknown argument '" + args_[i] + "'\n" + usage_);
}

}  // namespace dome::cli

namespace {
void print_help() {
  std::cout << "usage: dome COMMAND [ARGS]\n\ncommands:\n";
  for (const auto& [name, cmd] : dome::cli::registry())
    std::printf("  %-10s %s\n", name.c_str(), cmd.summary.c_str());
  std::cout << "\n`dome COMMAND --help` shows a command's options.\n";
}
}  // namespace

int main(int argc, char** argv) {
  using namespace dome::cli;
  if (argc < 2 || std::string(argv[1]) == "help" || std::string(argv[1]) == "--help") {
    print_help();
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  auto it = registry().find(argv[1]);
  if (it == registry().end()) {
    std::cerr << "dome: unknown command '" << argv[1] << "'\n";
    print_help();
    return kExitBadInput;
  }
  Args args(argv + 2, argv + argc);
  for (const auto& a : args)
    if (a == "--help" || a == "-h") {
      std::cout << it->second.usage;
      return kExitOk;
    }
  try {
    return it->second.run(args);
  } catch (const dome::Error& e) {
    std::cerr << "dome " << argv[1] << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "dome " << argv[1] << ": internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
