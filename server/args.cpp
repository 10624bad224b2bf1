#include "server/args.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/error.h"

namespace meshrig::cli {

namespace {
Error bad(const std::string& msg) { return Error(ErrorCode::invalid_options, msg); }

const OptionSpec* find(const CommandSpec& spec, const std::string& name, char short_name) {
  for (const auto& o : spec.options)
    if ((!name.empty() && o.name == name) || (short_name && o.short_name == short_name)) return &o;
  return nullptr;
}
}  // namespace

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values.find(name);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

std::string Args::get_or(const std::string& name, const std::string& fallback) const {
  auto v = get(name);
  return v ? *v : fallback;
}

long long Args::get_int(const std::string& name, long long fallback, long long min,
                        long long max) const {
  auto v = get(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  long long x = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || errno == ERANGE || x < min || x > max)
    throw bad("--" + name + " must be an integer in [" + std::to_string(min) + ", " +
              std::to_string(max) + "], got '" + *v + "'");
  return x;
}

double Args::get_double(const std::string& name, double fallback, double min, double max) const {
  auto v = get(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || errno == ERANGE || !(x >= min && x <= max)) {
    std::ostringstream os;
    os << "--" << name << " must be a number in [" << min << ", " << max << "], got '" << *v << "'";
    throw bad(os.str());
  }
  return x;
}

Args parse(const CommandSpec& spec, int argc, char** argv) {
  Args a;
  bool only_positionals = false;
  for (int i = 0; i < argc; ++i) {
    std::string s = argv[i];
    if (only_positionals || s.size() < 2 || s[0] != '-') {
      a.positionals.push_back(s);
      continue;
    }
    if (s == "--") { only_positionals = true; continue; }
    if (s == "-h" || s == "--help") { a.help = true; continue; }
    const OptionSpec* o = nullptr;
    std::string value;
    bool has_inline = false;
    if (s.rfind("--", 0) == 0) {
      std::string name = s.substr(2);
      auto eq = name.find('=');
      if (eq != std::string::npos) { value = name.substr(eq + 1); name = name.substr(0, eq); has_inline = true; }
      o = find(spec, name, 0);
      if (!o) throw bad("unknown option '--" + name + "' for '" + spec.name + "' (see meshrig " + spec.name + " --help)");
    } else {
      if (s.size() != 2) throw bad("unknown option '" + s + "'");
      o = find(spec, "", s[1]);
      if (!o) throw bad("unknown option '" + s + "' for '" + spec.name + "' (see meshrig " + spec.name + " --help)");
    }
    if (o->optional_value) {
      a.values[o->name] = has_inline ? value : "";
    } else if (o->metavar.empty()) {
      if (has_inline) throw bad("option --" + o->name + " takes no value");
      a.values[o->name] = "1";
    } else {
      if (!has_inline) {
        if (i + 1 >= argc) throw bad("option --" + o->name + " needs a value (" + o->metavar + ")");
        value = argv[++i];
      }
      a.values[o->name] = value;
    }
  }
  if (a.help) return a;
  for (const auto& o : spec.options) {
    if (o.env.empty() || a.values.count(o.name)) continue;
    if (const char* e = std::getenv(o.env.c_str()); e && *e) a.values[o.name] = o.metavar.empty() ? "1" : e;
  }
  int n = static_cast<int>(a.positionals.size());
  if (n < spec.min_positionals) throw bad("missing argument; usage: " + spec.usage);
  if (n > spec.max_positionals) throw bad("unexpected argument '" + a.positionals[spec.max_positionals] + "'; usage: " + spec.usage);
  return a;
}

std::string help_text(const CommandSpec& spec) {
  std::ostringstream os;
  os << "usage: " << spec.usage << "\n\n" << spec.summary << "\n\noptions:\n";
  for (const auto& o : spec.options) {
    std::string left = "  ";
    left += o.short_name ? std::string("-") + o.short_name + ", " : "    ";
    left += "--" + o.name +
            (o.metavar.empty() ? "" : (o.optional_value ? "[=" + o.metavar + "]" : " " + o.metavar));
    os << left;
    if (left.size() < 30) os << std::string(30 - left.size(), ' ');
    else os << "\n" << std::string(30, ' ');
    os << o.help;
    if (!o.fallback.empty()) os << " (default: " << o.fallback << ")";
    if (!o.env.empty()) os << " [env " << o.env << "]";
    os << "\n";
  }
  os << "  -h, --help                  show this help\n";
  return os.str();
}

std::optional<Args> parse_or_help(const CommandSpec& spec, int argc, char** argv) {
  Args a = parse(spec, argc, argv);
  if (!a.help) return a;
  std::fputs(help_text(spec).c_str(), stdout);
  return std::nullopt;
}

}  // namespace meshrig::cli
