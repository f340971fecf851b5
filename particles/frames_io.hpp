// Reading and writing configurations: extended XYZ frames (OVITO-readable; Lattice, Time, pbc and
// Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1[:mass:R:1]) and CSV (species,x,y,vx,vy,radius[,mass]).
#pragma once
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

struct FormatError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One extended-XYZ frame; `precision` significant digits for the numbers.
void write_xyz_frame(std::ostream& out, const Configuration& c, int precision = 9);
void write_configuration_csv(std::ostream& out, const Configuration& c);
// All frames of an extended-XYZ file. Errors (FormatError) name the file and line. Species ids
// follow `species_order` when it is given (a grain of another species is an error), else the
// order in which the names first appear in each frame -- which, for a mixed start, is the order
// of a random first grain: callers that index species by a case's order must pass that order.
std::vector<Configuration> read_xyz_frames(const std::string& path,
                                           const std::vector<std::string>& species_order = {});
// A CSV (header species,x,y,vx,vy,radius[,mass]) or extended-XYZ file (its last frame, read and
// checked alone: the frames before it are counted through, not parsed), chosen by the first line. For CSV, Lx and Ly are 0 unless a "# Lx=.. Ly=.." comment line precedes the header.
Configuration read_configuration_file(const std::string& path);

}  // namespace granmix
