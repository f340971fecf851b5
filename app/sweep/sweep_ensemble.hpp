// Seed ensembles of a sweep: the points that differ only in `seed` are realisations of one scene.
// Per ensemble and per numeric result: the number of seeds, the mean, the sample standard
// deviation and the standard error of the mean (std / sqrt(n)); per text result (the phase
// label): the most common value (a tie lists the tied values) and the share of seeds that give
// it. A sweep without a `seed` axis has one-point ensembles (n = 1, no spread).
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace granmix {

struct EnsembleNumber {
  int n = 0;
  double mean = 0.0;
  double std = 0.0, sem = 0.0;  // 0 below two seeds (then has_spread is false)
  bool has_spread = false;
  std::vector<double> values;  // one per seed that reports it
};

// The statistics of one result over seeds: n, mean, sample standard deviation and standard error
// of the mean (std and sem 0 below two values); non-finite values are left out.
EnsembleNumber seed_statistics(const std::vector<double>& values);

struct EnsembleLabel {
  // The most common value; when several are equally common (two seeds that disagree) there is
  // no majority, and value lists them all, "a / b" in alphabetical order, with tied true.
  std::string value;
  int agree = 0, n = 0;  // seeds that give each of the values in `value`, seeds that give one
  bool tied = false;
};

struct Ensemble {
  std::vector<std::pair<std::string, std::string>> keys;  // the swept keys other than seed, in axis order
  std::vector<int> points;                                // sweep point indices
  std::vector<std::string> seeds;
  std::map<std::string, EnsembleNumber> numbers;
  std::map<std::string, EnsembleLabel> labels;
};

// rows: the sweep's points as summarise_sweep builds them ({"point", "keys": {axis: value},
// "results": {dotted key: value}}); axes in order. Ensembles come in the order of their first point.
std::vector<Ensemble> seed_ensembles(const nlohmann::json& rows, const std::vector<std::string>& axes);

// ensembles.csv: one row per ensemble: the non-seed keys, seeds, then for each numeric result
// <key>.mean, <key>.sem, <key>.std, <key>.n and for each text result <key> (a tie "a / b"),
// <key>.share, <key>.n.
std::string ensembles_csv(const std::vector<Ensemble>& ensembles);

}  // namespace granmix
