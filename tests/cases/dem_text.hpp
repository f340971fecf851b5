// DemParams from the text of a case (its [tray], [species.*], [contact] and [dem] tables), named
// case.toml in messages: for tests of the schema and of what runs from it.
#pragma once
#include <memory>
#include <string>

#include "app/schema/section_dem.hpp"

namespace granmix::test {

// The paper's two species as in Fig. 1a (heavy b, light s, D = 1 cm, φ_b = 0.37, φ_s = 0.41).
inline const std::string kPaperSpecies = R"(
[species.b]
mass = 1.0
diameter = 1.0
mu = 0.28
area_fraction = 0.37
[species.s]
mass = 0.03
diameter = 1.0
mu = 0.34
area_fraction = 0.41
)";

inline DemParams parse_dem_text(const std::string& text) {
  auto doc = schema::parse_toml_string(text, "case.toml");
  schema::Section root(&doc, "", std::make_shared<const std::string>("case.toml"));
  return parse_dem(root);
}

}  // namespace granmix::test
