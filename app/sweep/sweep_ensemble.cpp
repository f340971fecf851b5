// Grouping of sweep points into seed ensembles and their statistics (see sweep_ensemble.hpp).
#include "app/sweep/sweep_ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "common/csv_line.hpp"

namespace granmix {

using nlohmann::json;

namespace {
std::string number_text(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

void finish_numbers(Ensemble& e, const std::map<std::string, std::vector<double>>& values) {
  for (const auto& [k, v] : values) e.numbers[k] = seed_statistics(v);
}

void finish_labels(Ensemble& e, const std::map<std::string, std::map<std::string, int>>& counts) {
  for (const auto& [k, c] : counts) {
    EnsembleLabel l;
    for (const auto& [value, n] : c) {
      l.n += n;
      if (n > l.agree) {
        l.agree = n;
        l.value = value;
        l.tied = false;
      } else if (n == l.agree) {  // a tie is no majority: every tied label, in map (alphabetical) order
        l.value += " / " + value;
        l.tied = true;
      }
    }
    e.labels[k] = l;
  }
}
}  // namespace

EnsembleNumber seed_statistics(const std::vector<double>& values) {
  EnsembleNumber s;
  for (double x : values)
    if (std::isfinite(x)) s.values.push_back(x);
  const std::vector<double>& v = s.values;
  s.n = static_cast<int>(v.size());
  for (double x : v) s.mean += x / v.size();
  if (v.size() >= 2) {
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
    s.sem = s.std / std::sqrt(static_cast<double>(v.size()));
    s.has_spread = true;
  }
  return s;
}

std::vector<Ensemble> seed_ensembles(const json& rows, const std::vector<std::string>& axes) {
  std::vector<Ensemble> out;
  std::vector<std::map<std::string, std::vector<double>>> values;
  std::vector<std::map<std::string, std::map<std::string, int>>> labels;
  std::map<std::vector<std::pair<std::string, std::string>>, std::size_t> index;
  for (const auto& row : rows) {
    std::vector<std::pair<std::string, std::string>> keys;
    std::string seed;
    for (const auto& a : axes) {
      const json v = row.contains("keys") ? row["keys"].value(a, json()) : json();
      const std::string text = v.is_string() ? v.get<std::string>() : v.dump();
      if (a == "seed")
        seed = text;
      else
        keys.emplace_back(a, text);
    }
    auto it = index.find(keys);
    if (it == index.end()) {
      it = index.emplace(keys, out.size()).first;
      out.push_back(Ensemble{keys, {}, {}, {}, {}});
      values.emplace_back();
      labels.emplace_back();
    }
    Ensemble& e = out[it->second];
    e.points.push_back(row.value("point", -1));
    e.seeds.push_back(seed);
    if (!row.contains("results")) continue;
    for (auto r = row["results"].begin(); r != row["results"].end(); ++r) {
      if (r->is_number()) values[it->second][r.key()].push_back(r->get<double>());
      if (r->is_string()) ++labels[it->second][r.key()][r->get<std::string>()];
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    finish_numbers(out[i], values[i]);
    finish_labels(out[i], labels[i]);
  }
  return out;
}

std::string ensembles_csv(const std::vector<Ensemble>& ensembles) {
  std::set<std::string> number_keys, label_keys;
  for (const auto& e : ensembles) {
    for (const auto& [k, v] : e.numbers) number_keys.insert(k);
    for (const auto& [k, v] : e.labels) label_keys.insert(k);
  }
  std::ostringstream s;
  if (!ensembles.empty())
    for (const auto& [k, v] : ensembles.front().keys) s << csv_text(k) << ",";
  s << "seeds";
  // .n: the seeds that report the result (λ, say, may be undetected in some), of `seeds`.
  for (const auto& k : number_keys) s << "," << k << ".mean," << k << ".sem," << k << ".std," << k << ".n";
  for (const auto& k : label_keys) s << "," << k << "," << k << ".share," << k << ".n";
  s << "\n";
  for (const auto& e : ensembles) {
    for (const auto& [k, v] : e.keys) s << csv_text(v) << ",";
    s << e.seeds.size();
    for (const auto& k : number_keys) {
      const auto it = e.numbers.find(k);
      if (it == e.numbers.end() || it->second.n == 0) {
        s << ",,,,0";
        continue;
      }
      const EnsembleNumber& n = it->second;
      s << "," << number_text(n.mean) << "," << (n.has_spread ? number_text(n.sem) : "") << ","
        << (n.has_spread ? number_text(n.std) : "") << "," << n.n;
    }
    for (const auto& k : label_keys) {
      const auto it = e.labels.find(k);
      if (it == e.labels.end()) {
        s << ",,,0";
        continue;
      }
      s << "," << csv_text(it->second.value) << ","
        << number_text(static_cast<double>(it->second.agree) / std::max(1, it->second.n)) << ","
        << it->second.n;
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace granmix
