// Reading back the numeric CSV files granmix writes (no quoting: their cells are numbers and
// plain words): a line split at the commas, a file's header as column name → index, a numeric
// file as columns by name. And, for the files with free text (sweep.csv, ensembles.csv), a cell
// quoted as RFC 4180 asks where it holds a comma, a quote or a line break.
#pragma once
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace granmix {

inline std::string csv_text(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A trailing comma gives a last, empty cell.
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// Opens `path` into `in` and reads its header line; throws std::runtime_error naming the file
// when it cannot be read, is empty, or lacks one of the `required` columns.
inline std::map<std::string, std::size_t> open_csv(std::ifstream& in, const std::string& path,
                                                   std::initializer_list<const char*> required) {
  in.open(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> head = split_csv_line(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  for (const char* need : required)
    if (!col.count(need)) throw std::runtime_error(path + ": no column " + need);
  return col;
}

// A whole numeric CSV as columns by header name; empty or missing cells are NaN, blank lines
// are skipped. Throws as open_csv does.
inline std::map<std::string, std::vector<double>> read_csv_columns(const std::string& path) {
  std::ifstream in;
  const std::map<std::string, std::size_t> col = open_csv(in, path, {});
  std::map<std::string, std::vector<double>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    for (const auto& [name, i] : col)
      out[name].push_back(i < cells.size() && !cells[i].empty() ? std::strtod(cells[i].c_str(), nullptr)
                                                                : std::nan(""));
  }
  return out;
}

}  // namespace granmix
