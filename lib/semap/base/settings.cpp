#include "semap/base/settings.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

namespace {

double Number(const std::string& text, const std::string& bounds) {
  const std::string t = Trim(text);
  char* end = nullptr;
  const double value = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0') throw std::invalid_argument("bad bounds '" + bounds + "'");
  return value;
}

std::string Reason(const Setting& s) {
  const std::string& b = s.bounds.text;
  std::string reason = b.empty() ? "must be finite" : (b[0] == '[' || b[0] == '(' ? "must be in " : "must be ") + b;
  return s.unit.empty() || b.empty() ? reason : reason + " " + s.unit;
}

Setting Row(std::string flag, Setting::Field field, std::string unit, std::string help, const std::string& bounds) {
  Setting s;
  s.flag = std::move(flag);
  s.field = std::move(field);
  s.unit = std::move(unit);
  s.help = std::move(help);
  s.bounds = ParseBounds(bounds);
  return s;
}

}  // namespace

bool Bounds::Contains(double value) const {
  if (!std::isfinite(value)) return false;
  if (lo_open ? !(value > lo) : !(value >= lo)) return false;
  return hi_open ? value < hi : value <= hi;
}

Bounds ParseBounds(const std::string& text) {
  Bounds b;
  b.text = Trim(text);
  const std::string& t = b.text;
  if (t.empty()) return b;
  if (t[0] == '[' || t[0] == '(') {
    const auto comma = t.find(',');
    const char close = t.back();
    if (comma == std::string::npos || (close != ']' && close != ')')) {
      throw std::invalid_argument("bad bounds '" + t + "'");
    }
    b.lo = Number(t.substr(1, comma - 1), t);
    b.hi = Number(t.substr(comma + 1, t.size() - comma - 2), t);
    b.lo_open = t[0] == '(';
    b.hi_open = close == ')';
  } else if (t.rfind(">=", 0) == 0) {
    b.lo = Number(t.substr(2), t);
  } else if (t.rfind("<=", 0) == 0) {
    b.hi = Number(t.substr(2), t);
  } else if (t[0] == '>') {
    b.lo = Number(t.substr(1), t);
    b.lo_open = true;
  } else if (t[0] == '<') {
    b.hi = Number(t.substr(1), t);
    b.hi_open = true;
  } else {
    throw std::invalid_argument("bad bounds '" + t + "'");
  }
  return b;
}

Setting Real(std::string flag, double* field, std::string unit, std::string help, const std::string& bounds) {
  return Row(std::move(flag), field, std::move(unit), std::move(help), bounds);
}

Setting Integer(std::string flag, int* field, std::string unit, std::string help, const std::string& bounds) {
  return Row(std::move(flag), field, std::move(unit), std::move(help), bounds);
}

Setting Switch(std::string flag, bool* field, std::string help) {
  Setting s = Row(std::move(flag), field, "", std::move(help), "");
  s.is_switch = true;
  return s;
}

Setting Boolean(std::string flag, bool* field, std::string help) {
  return Row(std::move(flag), field, "", std::move(help), "");
}

Setting Text(std::string flag, std::string* field, std::string value_name, std::string help) {
  return Row(std::move(flag), field, std::move(value_name), std::move(help), "");
}

Setting List(std::string flag, std::vector<std::string>* field, std::string help) {
  return Row(std::move(flag), field, "", std::move(help), "");
}

Setting Choice(std::string flag, ChoiceField field, std::string help) {
  return Row(std::move(flag), std::move(field), "", std::move(help), "");
}

void Append(SettingTable& table, const SettingTable& more) { table.insert(table.end(), more.begin(), more.end()); }

const Setting* FindSetting(const SettingTable& table, const std::string& flag) {
  for (const Setting& s : table) {
    if (s.flag == flag) return &s;
  }
  return nullptr;
}

void CheckSettings(const SettingTable& table) {
  for (const Setting& s : table) {
    bool ok = true;
    if (const auto* real = std::get_if<double*>(&s.field)) ok = s.bounds.Contains(**real);
    if (const auto* integer = std::get_if<int*>(&s.field)) ok = s.bounds.Contains(**integer);
    if (!ok) throw UsageError("--" + s.flag, Reason(s));
  }
}

std::string FormatReal(double value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

std::string ValueText(const Setting& setting) {
  struct Visit {
    std::string operator()(double* v) const { return FormatReal(*v); }
    std::string operator()(int* v) const { return std::to_string(*v); }
    std::string operator()(bool* v) const { return *v ? "true" : "false"; }
    std::string operator()(std::string* v) const { return *v; }
    std::string operator()(std::vector<std::string>* v) const {
      std::string joined;
      for (const std::string& item : *v) joined += (joined.empty() ? "" : ",") + item;
      return joined;
    }
    std::string operator()(const ChoiceField& c) const { return c.get(); }
  };
  return std::visit(Visit{}, setting.field);
}

void SetFromText(const Setting& setting, const std::string& text) {
  const std::string value = Trim(text);
  const std::string flag = "--" + setting.flag;
  struct Visit {
    const std::string& value;
    const std::string& flag;
    void operator()(double* v) const {
      char* end = nullptr;
      const double number = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0') throw UsageError(flag, "must be a number, not '" + value + "'");
      *v = number;
    }
    void operator()(int* v) const {
      int number = 0;
      const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), number);
      if (value.empty() || error != std::errc() || end != value.data() + value.size()) {
        throw UsageError(flag, "must be an integer, not '" + value + "'");
      }
      *v = number;
    }
    void operator()(bool* v) const {
      if (value != "true" && value != "false") throw UsageError(flag, "must be true or false, not '" + value + "'");
      *v = value == "true";
    }
    void operator()(std::string* v) const { *v = value; }
    void operator()(std::vector<std::string>* v) const {
      v->clear();
      size_t start = 0;
      while (start <= value.size()) {
        const size_t comma = std::min(value.find(',', start), value.size());
        const std::string item = Trim(value.substr(start, comma - start));
        if (!item.empty()) v->push_back(item);
        start = comma + 1;
      }
    }
    void operator()(const ChoiceField& c) const { c.set(value); }
  };
  std::visit(Visit{value, flag}, setting.field);
}

std::string SettingsIni(const SettingTable& table) {
  std::string text;
  for (const Setting& s : table) {
    if (const auto* list = std::get_if<std::vector<std::string>*>(&s.field)) {
      for (const std::string& item : **list) text += s.flag + " = " + item + "\n";
      continue;
    }
    const std::string value = ValueText(s);
    if (!value.empty()) text += s.flag + " = " + value + "\n";
  }
  return text;
}

}  // namespace semap
