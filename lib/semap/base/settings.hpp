// A setting table describes the fields of a config struct once: flag name,
// the field it binds to, unit, help and bounds. The CLI builds its options
// from it, Validate() checks its bounds, and config.ini and summary.json are
// written from it. Values as text are what a --config file holds ("0.4", "true").
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace semap {

/// An enumerated setting: its value as a name, and the parser that sets it
/// (throws UsageError naming the flag and the accepted names).
struct ChoiceField {
  std::function<std::string()> get;
  std::function<void(const std::string&)> set;
};

/// Allowed range of a number, written as it reads in a message: "> 0",
/// ">= 0", "< 1", "<= 1", "[1, 64]", "(0, 180]", "[0, 0.5)", "(0, 1)"; ""
/// allows any finite value. Every real setting must be finite.
struct Bounds {
  std::string text;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool Contains(double value) const;
};
/// Throws std::invalid_argument on a malformed bounds text (a bug of a table).
Bounds ParseBounds(const std::string& text);

struct Setting {
  using Field = std::variant<double*, int*, bool*, std::string*, std::vector<std::string>*, ChoiceField>;
  std::string flag;     ///< without the dashes: "icp-voxel"
  Field field;          ///< where the value lives (the table does not own it)
  std::string unit;     ///< numbers: "m", "deg", "px", ... or ""; text and choices: the value's form ("FILE", "WxH")
  std::string help;     ///< one line for --help (the unit is appended there)
  Bounds bounds;        ///< numbers only
  bool is_switch = false;  ///< bool: a flag without a value on the command line (--score-weight)
};

/// The settings of one config struct (or of several, appended), in --help order.
using SettingTable = std::vector<Setting>;

// Rows of a table; `bounds` as in Bounds.
Setting Real(std::string flag, double* field, std::string unit, std::string help, const std::string& bounds = "");
Setting Integer(std::string flag, int* field, std::string unit, std::string help, const std::string& bounds = "");
Setting Switch(std::string flag, bool* field, std::string help);   ///< --flag alone sets true
Setting Boolean(std::string flag, bool* field, std::string help);  ///< --flag true|false
Setting Text(std::string flag, std::string* field, std::string value_name, std::string help);
Setting List(std::string flag, std::vector<std::string>* field, std::string help);
Setting Choice(std::string flag, ChoiceField field, std::string help);

/// An enum setting from its parser and its name function:
/// Choice("crop", &c.crop, ParseCropBox, ToString, "...").
template <typename E>
Setting Choice(std::string flag, E* field, E (*parse)(const std::string&), const char* (*name)(E), std::string help) {
  return Choice(std::move(flag), ChoiceField{[field, name] { return std::string(name(*field)); },
                                             [field, parse](const std::string& text) { *field = parse(text); }},
                std::move(help));
}

/// Appends `more` to `table`.
void Append(SettingTable& table, const SettingTable& more);

/// The row of `flag`, or nullptr.
const Setting* FindSetting(const SettingTable& table, const std::string& flag);

/// Throws UsageError("--flag", "must be ...") for the first number outside
/// its bounds (or not finite). Cross-field rules stay in each Validate().
void CheckSettings(const SettingTable& table);

/// The shortest decimal text that reads back as exactly `value` ("0.4").
std::string FormatReal(double value);

/// A scalar setting's value as text (a list: its items joined by ",").
std::string ValueText(const Setting& setting);

/// Sets the field of `setting` from its text as a --config file writes it
/// ("0.4", "12", "true"/"false", a choice's name; a list takes comma-separated
/// items). Throws UsageError naming the flag on text that does not parse; the
/// bounds are checked by CheckSettings.
void SetFromText(const Setting& setting, const std::string& text);

/// Every setting as --config lines, "flag = value", in table order; a list
/// gives one line per item, an empty text none.
std::string SettingsIni(const SettingTable& table);

}  // namespace semap
