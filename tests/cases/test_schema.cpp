// The strict case schema: values, ranges, unknown keys with suggestions, locations, overrides.
#include <catch2/catch.hpp>

#include "app/schema/schema.hpp"

using namespace granmix::schema;

namespace {
struct Doc {
  toml::table table;
  std::shared_ptr<const std::string> file = std::make_shared<const std::string>("scene.toml");
  explicit Doc(const std::string& text) : table(parse_toml_string(text, "scene.toml")) {}
  Section root() { return Section(&table, "", file); }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("numbers, integers, strings and choices are read with their defaults") {
  Doc d("[dem]\nt_end = 2.5\nsteps = 10\ninit = \"mixed\"\n");
  Section root = d.root();
  Section dem = root.table("dem");
  CHECK(dem.number("t_end", 1.0, Range::positive()) == 2.5);
  CHECK(dem.number("dt", 6e-6) == 6e-6);  // absent: the default
  CHECK(dem.integer("steps", 0) == 10);
  CHECK(dem.number("steps", 0.0) == 10.0);  // an integer is a number
  CHECK(dem.choice("init", "segregated", {"segregated", "mixed", "file"}) == "mixed");
  CHECK_NOTHROW(dem.finish());
}

TEST_CASE("an out-of-range value names file, line, column, key and the allowed range") {
  Doc d("name = \"x\"\n[species.b]\nmass = -1.0\n");
  Section root = d.root();
  Section b = root.table("species").table("b");
  const std::string msg = error_of([&] { b.number("mass", 1.0, Range::positive()); });
  CHECK(msg == "scene.toml:3:8: species.b.mass: expected a number > 0, found -1");
}

TEST_CASE("a wrong type is an error, never a silent default") {
  Doc d("[dem]\nt_end = \"long\"\n");
  Section root = d.root();
  Section dem = root.table("dem");
  const std::string msg = error_of([&] { dem.number("t_end", 1.0); });
  CHECK(msg.find("dem.t_end: expected a finite number, found a string \"long\"") != std::string::npos);
  CHECK(msg.find("scene.toml:2:") == 0);
}

TEST_CASE("an unknown key is reported with the nearest valid key") {
  Doc d("[dem]\nt_ned = 3\n");
  Section root = d.root();
  Section dem = root.table("dem");
  dem.number("t_end", 1.0);
  dem.number("dt", 1.0);
  const std::string msg = error_of([&] { dem.finish(); });
  CHECK(msg.find("scene.toml:2:9: dem.t_ned: unknown key (did you mean \"dem.t_end\"?)") != std::string::npos);
}

TEST_CASE("NaN and Inf are refused (TOML allows them as literals)") {
  Doc d("[tray]\nA = nan\nnu = inf\n");
  Section root = d.root();
  Section tray = root.table("tray");
  CHECK(error_of([&] { tray.number("A", 0.0); }).find("NaN and Inf are not allowed") != std::string::npos);
  CHECK(error_of([&] { tray.number("nu", 0.0); }).find("tray.nu") != std::string::npos);
}

TEST_CASE("ranges describe themselves and test their ends") {
  CHECK(Range::open_closed(0, 1).contains(1.0));
  CHECK_FALSE(Range::open_closed(0, 1).contains(0.0));
  CHECK(Range::open_closed(0, 1).describe() == "a number in (0, 1]");
  CHECK(Range::nonnegative().contains(0.0));
  CHECK_FALSE(Range::positive().contains(0.0));
}

TEST_CASE("malformed TOML is reported with its line") {
  const std::string msg = error_of([] { parse_toml_string("[dem\nt_end = 1\n", "bad.toml"); });
  CHECK(msg.rfind("bad.toml:1:", 0) == 0);
  CHECK(msg.find("malformed TOML") != std::string::npos);
}

TEST_CASE("set overrides parse TOML values and create missing tables") {
  Doc d("[dem]\nt_end = 1.0\n");
  apply_override(d.table, "dem.t_end=4");
  apply_override(d.table, "model.method=adams");       // bare word → string
  apply_override(d.table, "model.snapshots=[1, 2.5]");
  Section root = d.root();
  CHECK(root.table("dem").number("t_end", 0.0) == 4.0);
  Section model = root.table("model");
  CHECK(model.string("method", "") == "adams");
  CHECK(model.numbers("snapshots", {}) == std::vector<double>{1.0, 2.5});
  CHECK_THROWS_AS(apply_override(d.table, "dem.t_end"), InputError);
  CHECK_THROWS_AS(apply_override(d.table, "dem.t_end.x=1"), InputError);  // t_end is not a table
}

TEST_CASE("set overrides take quoted key segments with dots, as TOML writes them") {
  Doc d("[sweep.values]\n\"tray.nu\" = [4.0, 8.0, 12.0]\n");
  apply_override(d.table,
                 "sweep.values.\"tray.nu\"=[12.0, 16.0]");         // a sweep shortened from the command line
  apply_override(d.table, "sweep.values.'species.s.mu' = [0.3]");  // single quotes, blanks around '='
  apply_override(d.table, "dem.note=\"a=b\"");                     // '=' in the value
  const toml::table* values = d.table["sweep"]["values"].as_table();
  REQUIRE(values != nullptr);
  CHECK(values->size() == 2);  // replaced, not added beside: no key "\"tray" or "nu\""
  const toml::array* nu = (*values)["tray.nu"].as_array();
  REQUIRE(nu != nullptr);
  CHECK(nu->size() == 2);
  CHECK((*nu)[1].value<double>() == 16.0);
  CHECK((*values)["species.s.mu"].as_array() != nullptr);
  CHECK(d.table["dem"]["note"].value<std::string>() == "a=b");
  CHECK_THROWS_AS(apply_override(d.table, "sweep.values.\"tray.nu=[1]"), InputError);  // unterminated quote
  CHECK_THROWS_AS(apply_override(d.table, "sweep..x=1"), InputError);                  // empty segment
  apply_override(d.table, "dem.\" spaced key\" = 1");  // a quoted segment keeps its blanks
  CHECK(d.table["dem"][" spaced key"].value<std::int64_t>() == 1);
  apply_override(d.table, "dem . t end = 2");  // blanks inside a bare segment stay: an unknown key later
  CHECK(d.table["dem"]["t end"].value<std::int64_t>() == 2);
  apply_override(d.table, "sweep.values. \"tray.nu\" = [20.0]");  // blanks around a quoted segment go
  CHECK(values->size() == 2);
  CHECK((*values)["tray.nu"].as_array()->size() == 1);
}

TEST_CASE("nearest finds close misspellings and nothing for unrelated words") {
  CHECK(nearest("restitutoin", {"restitution", "kn"}) == "restitution");
  CHECK(nearest("Lx", {"lx", "Ly"}) == "lx");
  CHECK(nearest("banana", {"kn", "restitution"}).empty());
}

TEST_CASE("sub-tables are listed in file order") {
  Doc d("[species.s]\nmass = 1\n[species.b]\nmass = 2\n");
  Section root = d.root();
  CHECK(root.table("species").table_keys() == std::vector<std::string>{"s", "b"});
}
