#include "cli.hpp"

#include <unistd.h>

#include <boost/make_shared.hpp>

#include <csignal>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <iostream>
#include <map>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap::cli {

namespace {

/// what() of a Boost.ProgramOptions error. Boost substitutes placeholders
/// ("%value%") until none is left, so a value that holds one loops for ever
/// (found by fuzz_config); '%' in the substituted text becomes '?' first.
std::string MessageOf(const po::error& e) {
  struct Access : po::error_with_option_name {
    static std::map<std::string, std::string>& Substitutions(po::error_with_option_name& error) {
      return error.*(&Access::m_substitutions);
    }
  };
  const auto* named = dynamic_cast<const po::error_with_option_name*>(&e);
  if (!named) return e.what();
  po::error_with_option_name copy = *named;
  for (auto& substitution : Access::Substitutions(copy)) {
    std::replace(substitution.second.begin(), substitution.second.end(), '%', '?');
  }
  return copy.what();
}

/// Reads a --config file into `vm`. Unknown keys are an error (a typo must
/// not be ignored); every error names the file and line.
void StoreConfigFile(const std::string& path, const po::options_description& options, po::variables_map& vm,
                     const std::string& flag) {
  std::ifstream in;
  try {
    in = OpenText(path, "configuration file");
  } catch (const InputError& e) {
    throw UsageError(flag, e.what());
  }
  std::stringstream text;
  text << in.rdbuf();
  // Line numbers first: Boost names the key, not the line.
  std::istringstream lines(text.str());
  std::string line;
  std::vector<std::string> keys;
  for (int line_no = 1; std::getline(lines, line); ++line_no) {
    const auto first = line.find_first_not_of(" \t\r");
    std::string key;
    if (first != std::string::npos && line[first] != '#') {
      const auto eq = line.find('=');
      if (eq == std::string::npos || line[first] == '[') {
        throw UsageError(flag, path + ":" + std::to_string(line_no) + ": expected 'key = value', got '" +
                                         Excerpt(line.substr(first), 60) + "'");
      }
      key = line.substr(first, eq - first);
      key.erase(key.find_last_not_of(" \t") + 1);
      if (!options.find_nothrow(key, false)) {
        throw UsageError(flag, path + ":" + std::to_string(line_no) + ": unknown option '" +
                                         Excerpt(key, 60) + "'");
      }
    }
    keys.push_back(key);
  }
  std::istringstream parse(text.str());
  try {
    po::store(po::parse_config_file(parse, options, false), vm);
  } catch (const po::error_with_option_name& e) {
    const auto it = std::find(keys.begin(), keys.end(), e.get_option_name().substr(0, 2) == "--"
                                                            ? e.get_option_name().substr(2)
                                                            : e.get_option_name());
    const std::string where = it == keys.end() ? path : path + ":" + std::to_string(it - keys.begin() + 1);
    throw UsageError(flag, where + ": " + Excerpt(MessageOf(e), 200));
  } catch (const po::error& e) {
    throw UsageError(flag, path + ": " + Excerpt(MessageOf(e), 200));
  }
}

}  // namespace

std::string PeekFlag(int argc, char** argv, const std::string& flag) {
  std::string value;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == flag && i + 1 < argc) value = argv[++i];
    if (arg.rfind(flag + "=", 0) == 0) value = arg.substr(flag.size() + 1);
  }
  return value;
}

bool Parse(const Command& command, po::options_description& options,
           const po::positional_options_description& positional, int argc, char** argv,
           po::variables_map& vm) {
  po::options_description common("Common options");
  common.add_options()
      ("help,h", "print this help and exit")
      ("quiet,q", po::bool_switch(), "no progress line on stderr")
      (command.settings_flag.c_str(), po::value<std::string>()->value_name("FILE"),
       "read options from FILE (\"key = value\" lines, as written to config.ini); "
       "command-line flags override it");
  po::options_description all;
  all.add(options).add(common);

  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
    if (vm.count("help")) {
      std::cout << "Usage: " << command.synopsis << "\n\n" << all << "\n";
      if (!command.examples.empty()) std::cout << "Examples:\n" << command.examples << "\n";
      return false;
    }
    if (vm.count(command.settings_flag)) {
      StoreConfigFile(vm[command.settings_flag].as<std::string>(), options, vm, "--" + command.settings_flag);
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(command.name, Excerpt(MessageOf(e), 200) + " (see semap " + command.name + " --help)");
  }
  return true;
}

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void OnSignal(int signal) {
  g_signal = signal;
  std::signal(signal, SIG_DFL);  // a second one ends the process at once
}
}  // namespace

void InstallInterruptHandlers() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

void ThrowIfInterrupted() {
  if (g_signal != 0) throw Interrupted{static_cast<int>(g_signal)};
}

void PrintError(const std::string& message) { std::cerr << "semap: " << message << std::endl; }

void PrintNote(const std::string& message) { std::cerr << "semap: note: " << message << std::endl; }

Progress::Progress(std::string what, int total, bool quiet)
    : what_(std::move(what)),
      total_(total),
      quiet_(quiet),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

namespace {
std::string Line(const std::string& what, int done, int total, double elapsed_s) {
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  char buf[160];
  if (done < total && rate > 0) {
    std::snprintf(buf, sizeof buf, "%s %d/%d  %.1f %s/s  ETA %.0f s", what.c_str(), done, total,
                  rate, what.c_str(), (total - done) / rate);
  } else {
    std::snprintf(buf, sizeof buf, "%s %d/%d  %.1f %s/s  %.1f s", what.c_str(), done, total,
                  rate, what.c_str(), elapsed_s);
  }
  return buf;
}
}  // namespace

void Progress::Update(int done) {
  ThrowIfInterrupted();
  done_ = done;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  // On a terminal redraw in place; in a log, one line every 5 s.
  if (since_draw < (tty_ ? 0.2 : 5.0)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    std::cerr << "\r" << Line(what_, done, total_, elapsed) << "\033[K" << std::flush;
  } else {
    std::cerr << Line(what_, done, total_, elapsed) << "\n";
  }
}

void Progress::Finish() {
  if (quiet_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::cerr << (tty_ ? "\r" : "") << Line(what_, done_, total_, elapsed) << (tty_ ? "\033[K" : "")
            << "\n";
}

}  // namespace semap::cli

namespace semap::cli {

void AddSettings(po::options_description& options, const SettingTable& table) {
  for (const Setting& row : table) {
    const bool numeric = std::holds_alternative<double*>(row.field) || std::holds_alternative<int*>(row.field);
    const std::string help = numeric && !row.unit.empty() ? row.help + " [" + row.unit + "]" : row.help;
    struct Semantic {
      const Setting& row;
      po::value_semantic* operator()(double* v) const { return po::value(v)->default_value(*v, FormatReal(*v)); }
      po::value_semantic* operator()(int* v) const { return po::value(v)->default_value(*v, std::to_string(*v)); }
      po::value_semantic* operator()(bool* v) const {
        // A switch: "--flag" alone sets true; its default is the field's
        // value (which a preset may have set), and "--flag=false" clears it.
        if (row.is_switch) return po::value(v)->default_value(*v, *v ? "true" : "false")->implicit_value(true, "");
        return po::value(v)->default_value(*v, *v ? "true" : "false");
      }
      po::value_semantic* operator()(std::string* v) const {
        auto* value = po::value(v)->value_name(row.unit.empty() ? "TEXT" : row.unit);
        return v->empty() ? value : value->default_value(*v);
      }
      po::value_semantic* operator()(std::vector<std::string>* v) const {
        return po::value<std::vector<std::string>>()->composing()->value_name("LIST")->notifier(
            [v](const std::vector<std::string>& items) { *v = SplitList(items); });
      }
      po::value_semantic* operator()(const ChoiceField& c) const {
        return po::value<std::string>()
            ->value_name(row.unit.empty() ? "NAME" : row.unit)
            ->default_value(c.get())
            ->notifier(c.set);
      }
    };
    options.add(boost::make_shared<po::option_description>(row.flag.c_str(), std::visit(Semantic{row}, row.field),
                                                           help.c_str()));
  }
}

SettingTable Except(const SettingTable& table, const SettingTable& minus) {
  SettingTable rest;
  for (const Setting& row : table) {
    if (!FindSetting(minus, row.flag)) rest.push_back(row);
  }
  return rest;
}

std::string ConfigText(const po::variables_map& vm, const SettingTable& table) {
  std::ostringstream out;
  out << "# semap configuration; read back with --config FILE\n";
  for (const auto& [key, value] : vm) {
    if (key == "config" || key == "help" || key == "quiet" || FindSetting(table, key) || value.empty() ||
        value.defaulted()) {
      continue;
    }
    const boost::any& v = value.value();
    if (const auto* s = boost::any_cast<std::string>(&v)) {
      out << key << " = " << *s << "\n";
    } else if (const auto* i = boost::any_cast<int>(&v)) {
      out << key << " = " << *i << "\n";
    } else if (const auto* d = boost::any_cast<double>(&v)) {
      out << key << " = " << FormatReal(*d) << "\n";
    } else if (const auto* b = boost::any_cast<bool>(&v)) {
      out << key << " = " << (*b ? "true" : "false") << "\n";
    } else if (const auto* list = boost::any_cast<std::vector<std::string>>(&v)) {
      for (const auto& item : *list) out << key << " = " << item << "\n";
    }
  }
  out << SettingsIni(table);
  return out.str();
}

std::vector<std::string> SplitList(const std::vector<std::string>& values) {
  std::vector<std::string> items;
  for (const auto& value : values) {
    std::stringstream in(value);
    std::string item;
    while (std::getline(in, item, ',')) {
      item.erase(0, item.find_first_not_of(" \t"));
      item.erase(item.find_last_not_of(" \t") + 1);
      if (!item.empty()) items.push_back(item);
    }
  }
  return items;
}

}  // namespace semap::cli
