// Extended XYZ and CSV round trips; malformed files give errors that name file and line.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "dem_test_util.hpp"
#include "particles/frames_io.hpp"

using namespace granmix;
using namespace granmix::test;

TEST_CASE("XYZ and CSV round trips", "[io]") {
  DemParams p = paper_species_params(20, 4);
  Configuration c = make_config(p, {{0, 1.25, 1, 0.5, -0.25, 0.5}, {1, 3.5, 2, 1e-3, 2, 0.35}});
  c.time = 1.5;
  c.mass = {1, 0.03};
  const auto dir = std::filesystem::temp_directory_path();
  const std::string xyz = (dir / "granmix_io_test.xyz").string(),
                    csv = (dir / "granmix_io_test.csv").string();
  {
    std::ofstream out(xyz);
    write_xyz_frame(out, c, 17);
    c.time = 2.5;
    write_xyz_frame(out, c, 17);
  }
  const auto frames = read_xyz_frames(xyz);
  REQUIRE(frames.size() == 2);
  CHECK(frames[1].time == 2.5);
  CHECK(frames[0].Lx == 20);
  CHECK(frames[0].x == c.x);
  CHECK(frames[0].vy == c.vy);
  CHECK(frames[0].species_names[frames[0].species[1]] == "s");
  CHECK(read_configuration_file(xyz).time == 2.5);
  {
    std::ofstream out(csv);
    write_configuration_csv(out, c);
  }
  const Configuration r = read_configuration_file(csv);
  CHECK(r.x == c.x);
  CHECK(r.mass == c.mass);
  CHECK(r.Ly == 4);
  {
    std::ofstream out(csv);
    out << "species,x,y,vx,vy,radius\nb,1,2,0,0,0.5\ns,1,oops,0,0,0.5\n";
  }
  try {
    read_configuration_file(csv);
    FAIL("no error");
  } catch (const FormatError& e) {
    CHECK(std::string(e.what()).find("granmix_io_test.csv:3") != std::string::npos);
  }
  std::filesystem::remove(xyz);
  std::filesystem::remove(csv);
}

TEST_CASE("XYZ frames read in a given species order whatever grain comes first", "[io]") {
  // A mixed start often writes a light grain first; by first appearance it would become species
  // 0, the index the case gives the heavy species, and every per-species analysis would take
  // the wrong grains.
  DemParams p = paper_species_params(20, 4);
  Configuration c = make_config(p, {{1, 1.25, 1, 0, 0, 0.35}, {0, 3.5, 2, 0, 0, 0.5}, {1, 6, 2, 0, 0, 0.35}});
  const auto path = (std::filesystem::temp_directory_path() / "granmix_io_order.xyz").string();
  {
    std::ofstream out(path);
    write_xyz_frame(out, c, 17);
  }
  const auto by_appearance = read_xyz_frames(path);
  CHECK(by_appearance[0].species_names.front() == "s");  // the light grain came first
  const auto ordered = read_xyz_frames(path, {"b", "s"});
  REQUIRE(ordered.size() == 1);
  CHECK(ordered[0].species_names == std::vector<std::string>{"b", "s"});
  CHECK(ordered[0].species == std::vector<int>{1, 0, 1});
  CHECK(ordered[0].radius[1] == 0.5);
  // A species the case does not know is an error naming the file and line.
  CHECK_THROWS_WITH(read_xyz_frames(path, {"b"}), Catch::Contains("granmix_io_order.xyz:3") &&
                                                      Catch::Contains("species 's' is not one of the case's (b)"));
  std::filesystem::remove(path);
}

TEST_CASE("the last frame of a file is read without the others, errors at their lines", "[io]") {
  // Three frames of 1, 2 and 2 grains with a blank line between the first two: the last frame
  // read alone equals the last of all frames read, and a bad grain in it is named at its own
  // line (line counting across the frames passed over), a short last frame at its end.
  const auto dir = std::filesystem::temp_directory_path();
  const std::string xyz = (dir / "granmix_io_last.xyz").string();
  const auto comment = [](double t) {
    return "Lattice=\"20 0 0 0 4 0 0 0 1\" Time=" + std::to_string(t) +
           " Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1\n";
  };
  const std::string first = "1\n" + comment(0.5) + "b 1 1 0 0 0 0 0.5\n\n",
                    second = "2\n" + comment(1.0) + "s 2 1 0 0.5 0 0 0.35\nb 5 2 0 0 -1 0 0.5\n";
  const auto write = [&](const std::string& text) { std::ofstream(xyz) << text; };
  write(first + second + "2\n" + comment(1.5) + "b 6 2 0 1 0 0 0.5\ns 9 3 0 0 0 0 0.35\n");
  const Configuration last = read_configuration_file(xyz);
  const auto all = read_xyz_frames(xyz);
  REQUIRE(all.size() == 3);
  CHECK(last.time == 1.5);
  CHECK(last.x == all.back().x);
  CHECK(last.vx == all.back().vx);
  CHECK(last.radius == all.back().radius);
  CHECK(last.species_names[last.species[0]] == "b");
  write(first + second + "2\n" + comment(1.5) + "b 6 2 0 1 0 0 0.5\ns 9 9 0 0 0 0 0.35\n");  // y = 9 > Ly
  CHECK_THROWS_WITH(read_configuration_file(xyz),
                    Catch::Contains("granmix_io_last.xyz:12") && Catch::Contains("outside the tray"));
  write(first + "3\n" + comment(1.0) + "b 5 2 0 0 -1 0 0.5\n");  // the last frame cut short
  CHECK_THROWS_WITH(read_configuration_file(xyz),
                    Catch::Contains("granmix_io_last.xyz:8") && Catch::Contains("frame ends early"));
  write("1\n" + comment(0.5) + second);  // an earlier frame cut short (its grain line missing)
  CHECK_THROWS(read_configuration_file(xyz));
  write("\n\n");
  CHECK_THROWS_WITH(read_configuration_file(xyz), Catch::Contains("no frames"));
}

TEST_CASE("grains that are not grains are refused with file and line", "[io]") {
  // A NaN position would reach the analysis' cell lists (a crash); each bad value names the
  // file and the line. Line 3 is the first grain of the frame.
  const auto dir = std::filesystem::temp_directory_path();
  const std::string xyz = (dir / "granmix_io_bad.xyz").string(), csv = (dir / "granmix_io_bad.csv").string();
  const std::string header = "2\nLattice=\"20 0 0 0 4 0 0 0 1\" Time=1 Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1\n";
  const auto frame_with = [&](const std::string& first_grain) {
    std::ofstream out(xyz);
    out << header << first_grain << "\ns 3 2 0 0 0 0 0.35\n";
  };
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"b nan 1 0 0 0 0 0.5", "finite"},        {"b 1 1 0 0 inf 0 0.5", "finite"},
      {"b 1 1 0 0 0 0 0", "radius must be > 0"}, {"b 1 -0.5 0 0 0 0 0.5", "outside the tray"},
      {"b 1 4.5 0 0 0 0 0.5", "outside the tray"}};
  for (const auto& [line, what] : bad) {
    frame_with(line);
    INFO(line);
    CHECK_THROWS_WITH(read_xyz_frames(xyz), Catch::Contains("granmix_io_bad.xyz:3") && Catch::Contains(what));
  }
  frame_with("b 1 1 0 0 0 0 0.5");
  CHECK(read_xyz_frames(xyz).size() == 1);  // the same frame with a good first grain is read
  {
    std::ofstream out(xyz);
    out << "1\nLattice=\"nan 0 0 0 4 0 0 0 1\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1\nb 1 1 0 0 0 0 0.5\n";
  }
  CHECK_THROWS_WITH(read_xyz_frames(xyz), Catch::Contains("granmix_io_bad.xyz:2") && Catch::Contains("Lx and Ly"));
  {
    std::ofstream out(csv);
    out << "species,x,y,vx,vy,radius,mass\nb,1,2,0,0,0.5,1\ns,1,2,0,0,0.35,-1\n";
  }
  CHECK_THROWS_WITH(read_configuration_file(csv), Catch::Contains("granmix_io_bad.csv:3") && Catch::Contains("mass"));
  std::filesystem::remove(xyz);
  std::filesystem::remove(csv);
}
