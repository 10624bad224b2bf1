// A small command-line parser shared by every subcommand: --name VALUE, --flag, positionals.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace meshrig::cli {

struct OptionSpec {
  std::string name;      // without dashes: "json", "output"
  std::string metavar;   // empty for a flag; else shown in --help ("DIR")
  std::string help;
  std::string fallback;  // default value shown in --help; empty if none
  char short_name = 0;   // 'o' for -o; 0 for none
  std::string env;       // environment variable read when the option is absent; empty for none
  bool optional_value = false;  // with a metavar: "--name" alone (value "") or "--name=VALUE"
};

struct CommandSpec {
  std::string name;         // "info"
  std::string usage;        // "meshrig info MESH [options]"
  std::string summary;      // one line
  std::vector<OptionSpec> options;
  int min_positionals = 0;
  int max_positionals = 0;
};

// Parsed arguments. Throws meshrig::Error(invalid_options) on unknown options or
// missing values; `help` is true when -h/--help was given.
struct Args {
  bool help = false;
  std::vector<std::string> positionals;
  std::map<std::string, std::string> values;  // only the options given (or from env)

  bool flag(const std::string& name) const { return values.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  // Integer/real getters throw Error(invalid_options) with the option's name on bad values.
  long long get_int(const std::string& name, long long fallback, long long min, long long max) const;
  double get_double(const std::string& name, double fallback, double min, double max) const;
};

Args parse(const CommandSpec& spec, int argc, char** argv);
std::string help_text(const CommandSpec& spec);
// parse(); on -h/--help prints help_text() to stdout and returns nullopt (exit 0).
std::optional<Args> parse_or_help(const CommandSpec& spec, int argc, char** argv);

}  // namespace meshrig::cli
