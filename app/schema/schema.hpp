// Strict reading of TOML case files. Every key read is recorded; finish() turns any key that was
// never read into an error that names the nearest valid key. Every error carries the file, line
// and column of the offending value and is thrown as InputError (the program exits with 2).
#pragma once
#include <toml++/toml.h>

#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/word_table.hpp"

namespace granmix::schema {

// Bad input: the program prints what() and exits with code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Allowed interval for a number. Factories say the common cases in words.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range nonnegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }
  static Range closed_open(double a, double b) { return {a, b, false, true}; }
  static Range open(double a, double b) { return {a, b, true, true}; }
  bool contains(double v) const;
  std::string describe() const;  // e.g. "a number > 0", "a number in (0, 1]"
};

// A view on one table of the case ("dem", "species.b", ...) that records the keys it reads.
class Section {
 public:
  Section(const toml::table* table, std::string path, std::shared_ptr<const std::string> file);

  const std::string& path() const { return path_; }  // "" for the root
  const std::string& file() const { return *file_; }
  bool present() const { return table_ != nullptr; }  // false for an absent optional table
  bool has(const std::string& key) const;

  double number(const std::string& key, double fallback, Range range = Range::any());
  std::optional<double> optional_number(const std::string& key, Range range = Range::any());
  std::int64_t integer(const std::string& key, std::int64_t fallback,
                       std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                       std::int64_t max = std::numeric_limits<std::int64_t>::max());
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  // One of `allowed`; an error lists them and suggests the nearest.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  // The same over a choice's word table: returns the value the word names. The error names the
  // key and every word of the table.
  template <class E, std::size_t N>
  E choice(const std::string& key, E fallback, const WordTable<E, N>& table) {
    return *find_word(table, choice(key, word_of(table, fallback), words_of(table)));
  }
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              Range range = Range::any());
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback);
  // A value that is either a number or one of the words in `words` (e.g. dt = "auto").
  // Returns the word, or std::nullopt and sets *value.
  std::optional<std::string> number_or_word(const std::string& key, double* value, Range range,
                                            const std::vector<std::string>& words);

  // The raw TOML node of a key (recorded as read), or nullptr; for values of any type (sweeps).
  const toml::node* raw(const std::string& key) { return node(key); }

  // A nested table; absent tables give a Section with present() == false (reads give fallbacks).
  Section table(const std::string& key);
  // Names of the sub-tables (e.g. the species under [species]), in file order.
  std::vector<std::string> table_keys() const;
  std::vector<std::string> keys() const;

  // Throws for every key present here that no reader asked for (with "did you mean ...").
  // Call after all reads of this section.
  void finish() const;

  // Throws InputError "file:line:col: path.key: expected <expected>, found <found>".
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& found) const;
  // Same, with a free-form message.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  std::string key_path(const std::string& key) const;  // "dem.t_end"
  std::string location(const std::string& key) const;  // "case.toml:12:9" (or file only)

 private:
  const toml::node* node(const std::string& key) const;
  const toml::table* table_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
  mutable std::set<std::string> used_;
};

// The nearest of `candidates` to `word` (Levenshtein distance), or "" if none is close.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

// Parses a TOML document; syntax errors become InputError with line and column.
toml::table parse_toml_file(const std::string& path);
toml::table parse_toml_string(const std::string& text, const std::string& name);

// Applies "--set section.key=value" overrides to a parsed document. The value is parsed as TOML
// (so 3, 0.5, "x", [1,2] and true work; a bare word is taken as a string).
void apply_override(toml::table& doc, const std::string& assignment);

}  // namespace granmix::schema
