#pragma once
// Strict check of a PCD v0.7 file (pointclouds.org, "The PCD file format") before PCL reads it: the header's
// fields must agree with each other (in the format's order; one SIZE, TYPE and COUNT per field; POINTS = WIDTH x
// HEIGHT; x, y and z 4-byte floats) and the file must hold all the data the header announces. PCL 1.13's reader trusts the header and
// crashed on corrupt ones (a segfault on random bytes), so a recording is checked here, frame by frame, first.
// Errors are ConfigError naming the file and what is wrong.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "domains/controlled/sensing/frame.hpp"

namespace mmt::controlled {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> sizes;    //!< bytes per element: 1, 2, 4 or 8
  std::vector<char> types;   //!< I (signed), U (unsigned) or F (float)
  std::vector<int> counts;   //!< elements per field
  std::uint64_t width = 0, height = 0, points = 0;
  PcdEncoding encoding = PcdEncoding::kAscii;
  std::size_t header_bytes = 0;  //!< offset of the data: the byte after the DATA line's newline
  std::size_t point_step = 0;    //!< bytes per point in the binary encodings
  std::uint64_t values_per_point = 0;  //!< numbers per point (the sum of COUNT)
};

//! Parses the header at the start of `bytes` (the file's beginning: at least up to the DATA line). `name` names
//! the input in errors.
PcdHeader parse_pcd_header(std::string_view bytes, const std::string& name);

//! The header of `file`, after checking that the file holds the data it announces (binary: every point;
//! binary_compressed: the size words and the compressed block; ascii: at least a digit and a separator per
//! value).
PcdHeader check_pcd_file(const std::filesystem::path& file);

//! PCL reads `file`, which passed check_pcd_file with header `checked`, into `out`, after checking that PCL
//! decoded exactly the points the header announces (PCL 1.13 converted past its buffer, or read another count,
//! when an ascii body held stray text: found by fuzz_pcd_file). RuntimeError naming the file otherwise.
void read_pcd_cloud(const std::filesystem::path& file, const PcdHeader& checked, Cloud& out);

}  // namespace mmt::controlled
