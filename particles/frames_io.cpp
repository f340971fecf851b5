// Extended XYZ and CSV I/O for Configuration. Positions are written as (x, y, 0), velocities as
// (vx, vy, 0); species by name. Readers are strict: every malformed line is an error with file:line.
#include "particles/frames_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/join.hpp"

namespace granmix {

namespace {

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw FormatError(path + ":" + std::to_string(line) + ": " + what);
}

double to_number(const std::string& s, const std::string& path, std::size_t line) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) fail(path, line, "not a number: '" + s + "'");
    return v;
  } catch (const std::logic_error&) {
    fail(path, line, "not a number: '" + s + "'");
  }
}

// The last grain read (line `line` of path) must be a grain: finite numbers, a positive radius,
// no negative mass, inside the walls when the tray's width is known. A NaN would otherwise reach
// the cell lists of the analysis; frames granmix writes always pass.
void check_last_grain(const Configuration& c, const std::string& path, std::size_t line) {
  const std::size_t i = c.x.size() - 1;
  for (double v : {c.x[i], c.y[i], c.vx[i], c.vy[i], c.radius[i]})
    if (!std::isfinite(v)) fail(path, line, "position, velocity and radius must be finite numbers");
  if (!(c.radius[i] > 0)) fail(path, line, "radius must be > 0");
  if (c.mass.size() == c.x.size() && !(c.mass[i] >= 0 && std::isfinite(c.mass[i])))
    fail(path, line, "mass must be a finite number >= 0");
  if (c.Ly > 0 && !(c.y[i] >= 0 && c.y[i] <= c.Ly)) {
    std::ostringstream what;
    what << "y = " << c.y[i] << " cm is outside the tray (0 <= y <= Ly = " << c.Ly << " cm)";
    fail(path, line, what.str());
  }
}

// The tray's size from a header (line `line`): finite and > 0; its time finite.
void check_tray(const Configuration& c, const std::string& path, std::size_t line) {
  if (!(std::isfinite(c.Lx) && c.Lx > 0 && std::isfinite(c.Ly) && c.Ly > 0))
    fail(path, line, "the tray's Lx and Ly must be finite and > 0");
  if (!std::isfinite(c.time)) fail(path, line, "Time must be a finite number");
}

// Value of key="..." or key=word in an XYZ comment line.
bool comment_value(const std::string& line, const std::string& key, std::string& value) {
  std::size_t pos = 0;
  for (;;) {
    pos = line.find(key + "=", pos);
    if (pos == std::string::npos) return false;
    if (pos == 0 || line[pos - 1] == ' ') break;
    pos += key.size();
  }
  pos += key.size() + 1;
  if (pos < line.size() && line[pos] == '"') {
    const std::size_t end = line.find('"', pos + 1);
    if (end == std::string::npos) return false;
    value = line.substr(pos + 1, end - pos - 1);
  } else {
    const std::size_t end = line.find(' ', pos);
    value = line.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
  }
  return true;
}

int species_index(Configuration& c, const std::string& name) {
  int s = c.species_id(name);
  if (s < 0) {
    c.species_names.push_back(name);
    s = static_cast<int>(c.species_names.size()) - 1;
  }
  return s;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') {
    std::istringstream in(line);
    std::string w;
    while (in >> w) out.push_back(w);
  } else {
    std::string cur;
    for (char ch : line) {
      if (ch == sep) {
        out.push_back(cur);
        cur.clear();
      } else if (ch != '\r' && ch != ' ') {
        cur += ch;
      }
    }
    out.push_back(cur);
  }
  return out;
}

// One grain from a row's words (the species first): the column of each quantity, mass −1 where
// the file has none; checked as check_last_grain checks it.
struct GrainColumns {
  int x, y, vx, vy, radius, mass;
};
void append_grain(Configuration& c, const std::vector<std::string>& w, const GrainColumns& col,
                  const std::string& path, std::size_t lineno) {
  c.species.push_back(species_index(c, w[0]));
  c.x.push_back(to_number(w[col.x], path, lineno));
  c.y.push_back(to_number(w[col.y], path, lineno));
  c.vx.push_back(to_number(w[col.vx], path, lineno));
  c.vy.push_back(to_number(w[col.vy], path, lineno));
  c.radius.push_back(to_number(w[col.radius], path, lineno));
  if (col.mass >= 0) c.mass.push_back(to_number(w[col.mass], path, lineno));
  check_last_grain(c, path, lineno);
}

}  // namespace

void write_xyz_frame(std::ostream& out, const Configuration& c, int precision) {
  char buf[256];
  out << c.size() << '\n';
  std::snprintf(buf, sizeof buf,
                "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 1\" "
                "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time=%.17g pbc=\"T F F\"\n",
                c.Lx, c.Ly, c.time);
  out << buf;
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s %.*g %.*g 0 %.*g %.*g 0 %.*g\n", c.species_names[c.species[i]].c_str(),
                  precision, c.x[i], precision, c.y[i], precision, c.vx[i], precision, c.vy[i], precision,
                  c.radius[i]);
    out << buf;
  }
}

void write_configuration_csv(std::ostream& out, const Configuration& c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "# Lx=%.17g Ly=%.17g Time=%.17g\n", c.Lx, c.Ly, c.time);
  out << buf << "species,x,y,vx,vy,radius,mass\n";
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  c.species_names[c.species[i]].c_str(), c.x[i], c.y[i], c.vx[i], c.vy[i], c.radius[i],
                  c.mass.empty() ? 0.0 : c.mass[i]);
    out << buf;
  }
}

namespace {
// One extended-XYZ frame from `in` (blank lines before it skipped; lineno counts the lines read)
// into *out, or, with out null, passed over: its count read, its comment line and its grain lines
// only counted (neither parsed nor checked). False at the end of the file.
bool next_xyz_frame(std::istream& in, const std::string& path, std::size_t& lineno,
                    const std::vector<std::string>& species_order, Configuration* out) {
  std::string line;
  do {
    if (!std::getline(in, line)) return false;
    ++lineno;
  } while (line.find_first_not_of(" \t\r") == std::string::npos);
  const double count = to_number(split(line, ' ').at(0), path, lineno);
  if (count < 0 || count != static_cast<double>(static_cast<long long>(count)))
    fail(path, lineno, "expected the number of atoms");
  const std::size_t n = static_cast<std::size_t>(count);
  if (!std::getline(in, line)) fail(path, lineno + 1, "missing comment line");
  ++lineno;
  if (!out) {
    for (std::size_t i = 0; i < n; ++i, ++lineno)
      if (!std::getline(in, line)) fail(path, lineno + 1, "frame ends early");
    return true;
  }
  Configuration& c = *out;
  c = Configuration{};
  c.species_names = species_order;
  std::string v;
  if (!comment_value(line, "Lattice", v)) fail(path, lineno, "missing Lattice=\"...\"");
  const auto lat = split(v, ' ');
  if (lat.size() != 9) fail(path, lineno, "Lattice needs 9 numbers");
  c.Lx = to_number(lat[0], path, lineno);
  c.Ly = to_number(lat[4], path, lineno);
  if (comment_value(line, "Time", v)) c.time = to_number(v, path, lineno);
  if (!comment_value(line, "Properties", v)) fail(path, lineno, "missing Properties=");
  const bool has_mass = v.find(":mass:R:1") != std::string::npos;
  if (v.rfind("species:S:1:pos:R:3:velo:R:3:radius:R:1", 0) != 0)
    fail(path, lineno, "Properties must start with species:S:1:pos:R:3:velo:R:3:radius:R:1");
  check_tray(c, path, lineno);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::getline(in, line)) fail(path, lineno + 1, "frame ends early");
    ++lineno;
    const auto w = split(line, ' ');
    if (w.size() < (has_mass ? 9u : 8u)) fail(path, lineno, "expected species x y z vx vy vz radius");
    if (!species_order.empty() && c.species_id(w[0]) < 0)
      fail(path, lineno, "species '" + w[0] + "' is not one of the case's (" + join(species_order) + ")");
    append_grain(c, w, {1, 2, 4, 5, 7, has_mass ? 8 : -1}, path, lineno);
  }
  return true;
}

// The last frame of an extended-XYZ file: the frames before it are passed over, not parsed or
// held (a long run's frames.xyz as an init file: one frame in memory, not hundreds).
Configuration last_xyz_frame(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FormatError("cannot open " + path);
  std::size_t lineno = 0, last_lineno = 0;
  std::streampos last = -1;
  for (;;) {
    const std::streampos at = in.tellg();
    const std::size_t at_line = lineno;
    if (!next_xyz_frame(in, path, lineno, {}, nullptr)) break;
    last = at;
    last_lineno = at_line;
  }
  if (last == std::streampos(-1)) throw FormatError(path + ": no frames");
  in.clear();
  in.seekg(last);
  Configuration c;
  next_xyz_frame(in, path, last_lineno, {}, &c);
  return c;
}
}  // namespace

std::vector<Configuration> read_xyz_frames(const std::string& path, const std::vector<std::string>& species_order) {
  std::ifstream in(path);
  if (!in) throw FormatError("cannot open " + path);
  std::vector<Configuration> frames;
  std::size_t lineno = 0;
  Configuration c;
  while (next_xyz_frame(in, path, lineno, species_order, &c)) frames.push_back(std::move(c));
  return frames;
}

Configuration read_configuration_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FormatError("cannot open " + path);
  std::string first;
  std::getline(in, first);
  in.close();
  if (first.rfind("species", 0) != 0 && first.rfind("#", 0) != 0) return last_xyz_frame(path);
  in.open(path);
  Configuration c;
  std::string line;
  std::size_t lineno = 0;
  bool header = false, has_mass = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    if (line[0] == '#') {
      std::string v;
      if (comment_value(line.substr(1), "Lx", v)) c.Lx = to_number(v, path, lineno);
      if (comment_value(line.substr(1), "Ly", v)) c.Ly = to_number(v, path, lineno);
      if (comment_value(line.substr(1), "Time", v)) c.time = to_number(v, path, lineno);
      continue;
    }
    const auto w = split(line, ',');
    if (!header) {
      if (w.size() < 6 || w[0] != "species" || w[1] != "x" || w[2] != "y" || w[3] != "vx" || w[4] != "vy" ||
          w[5] != "radius")
        fail(path, lineno, "expected header species,x,y,vx,vy,radius[,mass]");
      has_mass = w.size() >= 7 && w[6] == "mass";
      header = true;
      continue;
    }
    if (w.size() < (has_mass ? 7u : 6u)) fail(path, lineno, "too few columns");
    append_grain(c, w, {1, 2, 3, 4, 5, has_mass ? 6 : -1}, path, lineno);
  }
  if (!header) fail(path, lineno, "no header line");
  return c;
}

}  // namespace granmix
