// A table of the words a setting takes and the enum value each names: the one place a choice's
// text forms live (the case parser reads them, reports and plans print them back). Adding a
// choice is one row in its table plus its code.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace granmix {

template <class E>
struct Word {
  const char* word;
  E value;
};

template <class E, std::size_t N>
using WordTable = std::array<Word<E>, N>;

// The value `word` names, or std::nullopt when no row has it.
template <class E, std::size_t N>
std::optional<E> find_word(const WordTable<E, N>& table, std::string_view word) {
  for (const auto& row : table)
    if (word == row.word) return row.value;
  return std::nullopt;
}

// The word of `value` (every enumerator has a row; a value outside the table gives "").
template <class E, std::size_t N>
const char* word_of(const WordTable<E, N>& table, E value) {
  for (const auto& row : table)
    if (row.value == value) return row.word;
  return "";
}

// The words in table order.
template <class E, std::size_t N>
std::vector<std::string> words_of(const WordTable<E, N>& table) {
  std::vector<std::string> out;
  for (const auto& row : table) out.emplace_back(row.word);
  return out;
}

// "a, b or c".
template <class E, std::size_t N>
std::string list_words(const WordTable<E, N>& table) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i)
    out += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(table[i].word);
  return out;
}

// The value `word` names; throws std::invalid_argument "<what> '<word>': expected <words>".
template <class E, std::size_t N>
E parse_word(const WordTable<E, N>& table, const std::string& word, const std::string& what) {
  if (const auto v = find_word(table, word)) return *v;
  throw std::invalid_argument(what + " '" + word + "': expected " + list_words(table));
}

}  // namespace granmix
