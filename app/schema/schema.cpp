// Strict TOML case reading: see schema.hpp. Errors look like
//   case.toml:12:9: dem.t_end: expected a number > 0, found -1
#include "app/schema/schema.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace granmix::schema {

namespace {

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::string describe_value(const toml::node& n) {
  if (auto s = n.as_string()) return "\"" + s->get() + "\"";
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto f = n.as_floating_point()) return format_number(f->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  return type_name(n);
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::describe() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (!lo && !hi) return "a finite number";
  if (lo && !hi) return std::string("a number ") + (min_open ? "> " : ">= ") + format_number(min);
  if (!lo && hi) return std::string("a number ") + (max_open ? "< " : "<= ") + format_number(max);
  return std::string("a number in ") + (min_open ? "(" : "[") + format_number(min) + ", " +
         format_number(max) + (max_open ? ")" : "]");
}

Section::Section(const toml::table* table, std::string path, std::shared_ptr<const std::string> file)
    : table_(table), path_(std::move(path)), file_(std::move(file)) {}

const toml::node* Section::node(const std::string& key) const {
  used_.insert(key);
  if (!table_) return nullptr;
  return table_->get(key);
}

bool Section::has(const std::string& key) const { return table_ && table_->contains(key); }

std::string Section::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string Section::location(const std::string& key) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  const toml::source_region src = n ? n->source() : (table_ ? table_->source() : toml::source_region{});
  std::ostringstream s;
  s << *file_;
  if (src.begin.line > 0) {
    s << ":" << src.begin.line << ":" << src.begin.column;
  } else if (n) {
    s << " (--set)";
  }
  return s.str();
}

void Section::fail(const std::string& key, const std::string& expected, const std::string& found) const {
  throw InputError(location(key) + ": " + key_path(key) + ": expected " + expected + ", found " + found);
}

void Section::fail(const std::string& key, const std::string& message) const {
  throw InputError(location(key) + ": " + key_path(key) + ": " + message);
}

double Section::number(const std::string& key, double fallback, Range range) {
  auto v = optional_number(key, range);
  return v ? *v : fallback;
}

std::optional<double> Section::optional_number(const std::string& key, Range range) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  double v;
  if (auto i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else if (auto f = n->as_floating_point()) {
    v = f->get();
  } else {
    fail(key, range.describe(), type_name(*n) + " " + describe_value(*n));
  }
  if (!std::isfinite(v)) fail(key, range.describe(), format_number(v) + " (NaN and Inf are not allowed)");
  if (!range.contains(v)) fail(key, range.describe(), format_number(v));
  return v;
}

std::int64_t Section::integer(const std::string& key, std::int64_t fallback, std::int64_t min,
                              std::int64_t max) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  std::ostringstream want;
  want << "an integer";
  if (min != std::numeric_limits<std::int64_t>::min() && max != std::numeric_limits<std::int64_t>::max())
    want << " in [" << min << ", " << max << "]";
  else if (min != std::numeric_limits<std::int64_t>::min())
    want << " >= " << min;
  else if (max != std::numeric_limits<std::int64_t>::max())
    want << " <= " << max;
  auto i = n->as_integer();
  if (!i) {
    // Accept 1e3-style floats that are whole numbers: physicists write counts that way.
    auto f = n->as_floating_point();
    if (f && std::isfinite(f->get()) && std::floor(f->get()) == f->get() && std::fabs(f->get()) < 9e15) {
      const auto v = static_cast<std::int64_t>(f->get());
      if (v < min || v > max) fail(key, want.str(), std::to_string(v));
      return v;
    }
    fail(key, want.str(), type_name(*n) + " " + describe_value(*n));
  }
  if (i->get() < min || i->get() > max) fail(key, want.str(), std::to_string(i->get()));
  return i->get();
}

bool Section::boolean(const std::string& key, bool fallback) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  auto b = n->as_boolean();
  if (!b) fail(key, "true or false", type_name(*n) + " " + describe_value(*n));
  return b->get();
}

std::string Section::string(const std::string& key, const std::string& fallback) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  auto s = n->as_string();
  if (!s) fail(key, "a string", type_name(*n) + " " + describe_value(*n));
  return s->get();
}

std::string Section::choice(const std::string& key, const std::string& fallback,
                            const std::vector<std::string>& allowed) {
  std::string v = string(key, fallback);
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
  std::string found = "\"" + v + "\"";
  const std::string near = nearest(v, allowed);
  if (!near.empty()) found += " (did you mean \"" + near + "\"?)";
  fail(key, "one of " + list, found);
}

std::vector<double> Section::numbers(const std::string& key, const std::vector<double>& fallback,
                                     Range range) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  std::vector<double> out;
  if (n->is_integer() || n->is_floating_point()) {  // a single number is a list of one
    return {number(key, 0.0, range)};
  }
  auto arr = n->as_array();
  if (!arr) fail(key, "an array of numbers", type_name(*n));
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    double v;
    if (auto iv = e.as_integer())
      v = static_cast<double>(iv->get());
    else if (auto fv = e.as_floating_point())
      v = fv->get();
    else
      fail(key, "an array of numbers",
           type_name(e) + " " + describe_value(e) + " at index " + std::to_string(i));
    if (!range.contains(v))
      fail(key, "an array of " + range.describe() + "s", format_number(v) + " at index " + std::to_string(i));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> Section::strings(const std::string& key, const std::vector<std::string>& fallback) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  auto arr = n->as_array();
  if (!arr) fail(key, "an array of strings", type_name(*n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    auto s = arr->get(i)->as_string();
    if (!s) fail(key, "an array of strings", type_name(*arr->get(i)) + " at index " + std::to_string(i));
    out.push_back(s->get());
  }
  return out;
}

std::optional<std::string> Section::number_or_word(const std::string& key, double* value, Range range,
                                                   const std::vector<std::string>& words) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) {
    if (std::find(words.begin(), words.end(), s->get()) != words.end()) return s->get();
    std::string list;
    for (const auto& w : words) list += " or \"" + w + "\"";
    fail(key, range.describe() + list, "\"" + s->get() + "\"");
  }
  *value = number(key, *value, range);
  return std::nullopt;
}

Section Section::table(const std::string& key) {
  const toml::node* n = node(key);
  if (!n) return Section(nullptr, key_path(key), file_);
  auto t = n->as_table();
  if (!t) fail(key, "a table [" + key_path(key) + "]", type_name(*n));
  return Section(t, key_path(key), file_);
}

std::vector<std::string> Section::table_keys() const {
  std::vector<std::string> out;
  if (!table_) return out;
  for (auto&& [k, v] : *table_)
    if (v.is_table()) out.emplace_back(k.str());
  // toml++ keeps keys sorted; file order is what a reader expects (e.g. band order).
  std::sort(out.begin(), out.end(), [this](const std::string& a, const std::string& b) {
    const auto sa = table_->get(a)->source().begin, sb = table_->get(b)->source().begin;
    if (sa.line != sb.line) return sa.line < sb.line;
    return sa.column < sb.column;
  });
  return out;
}

std::vector<std::string> Section::keys() const {
  std::vector<std::string> out;
  if (!table_) return out;
  for (auto&& [k, v] : *table_) out.emplace_back(k.str());
  return out;
}

void Section::finish() const {
  if (!table_) return;
  const std::vector<std::string> known(used_.begin(), used_.end());
  for (auto&& [k, v] : *table_) {
    const std::string key(k.str());
    if (used_.count(key)) continue;
    const std::string near = nearest(key, known);
    std::string msg = "unknown key";
    if (!near.empty())
      msg += " (did you mean \"" + key_path(near) + "\"?)";
    else if (!known.empty()) {
      msg += "; valid keys here:";
      for (const auto& kk : known) msg += " " + kk;
    }
    fail(key, msg);
  }
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string w = lower(word);
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& cand : candidates) {
    const std::string c = lower(cand);
    // Optimal-string-alignment distance: a swapped pair of letters (t_ned) counts as one edit.
    const std::size_t n = w.size(), m = c.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i)
      for (std::size_t j = 1; j <= m; ++j) {
        d[i][j] =
            std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (w[i - 1] == c[j - 1] ? 0 : 1)});
        if (i > 1 && j > 1 && w[i - 1] == c[j - 2] && w[i - 2] == c[j - 1])
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    if (d[n][m] < best_d) {
      best_d = d[n][m];
      best = cand;
    }
  }
  // Close means: at most a third of the word's letters differ (at least 1, at most 3).
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  return best_d <= limit ? best : std::string();
}

toml::table parse_toml_string(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << name << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": malformed TOML: " << e.description();
    throw InputError(s.str());
  }
}

toml::table parse_toml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the case file (missing or unreadable)");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))  // a device or FIFO (e.g. /dev/zero) would be read forever
    throw InputError(path + ": the case file is not a regular file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_toml_string(buf.str(), path);
}

void apply_override(toml::table& doc, const std::string& assignment) {
  // The key's segments as TOML writes them: bare, or quoted ("…" or '…', no escapes) when they
  // hold a dot, e.g. sweep.values."tray.nu"=[12.0, 16.0]; blanks around a bare segment are
  // dropped, as around TOML's dots. The first '=' outside quotes ends the key.
  std::vector<std::string> parts(1);
  std::vector<bool> quoted(1, false);
  std::size_t eq = std::string::npos;
  for (std::size_t k = 0; k < assignment.size() && eq == std::string::npos; ++k) {
    const char ch = assignment[k];
    if (ch == '"' || ch == '\'') {
      const auto close = assignment.find(ch, k + 1);
      if (close == std::string::npos)
        throw InputError("--set " + assignment + ": unterminated quote in the key");
      if (parts.back().find_first_not_of(" \t") == std::string::npos)
        parts.back().clear();  // blanks before it
      parts.back() += assignment.substr(k + 1, close - k - 1);
      quoted.back() = true;
      k = close;
    } else if (ch == '.') {
      parts.emplace_back();
      quoted.push_back(false);
    } else if (ch == '=') {
      eq = k;
    } else if (!(quoted.back() && (ch == ' ' || ch == '\t'))) {  // blanks after a quoted segment go
      parts.back() += ch;
    }
  }
  for (std::size_t q = 0; q < parts.size(); ++q)
    if (!quoted[q]) {
      const auto first = parts[q].find_first_not_of(" \t"), last = parts[q].find_last_not_of(" \t");
      parts[q] = first == std::string::npos ? "" : parts[q].substr(first, last - first + 1);
    }
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected section.key=value");
  const std::string dotted = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  for (const auto& p : parts)
    if (p.empty()) throw InputError("--set " + assignment + ": empty key in \"" + dotted + "\"");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value);  // a bare word is a string
  }
  toml::table* t = &doc;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table())
      throw InputError("--set " + assignment + ": \"" + parts[i] + "\" is not a table in the case");
    t = n->as_table();
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

}  // namespace granmix::schema
