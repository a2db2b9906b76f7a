#pragma once
// Strict check of a PCD v0.7 file (pointclouds.org, "The PCD file format") before PCL reads it: the header's
// fields must agree with each other (one SIZE, TYPE and COUNT per field; POINTS = WIDTH x HEIGHT; x, y and z
// present) and the file must hold all the data the header announces. PCL 1.13's reader trusts the header and
// crashed on corrupt ones (a segfault on random bytes), so a recording is checked here, frame by frame, first.
// Errors are ConfigError naming the file and what is wrong.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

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
};

//! Parses the header at the start of `bytes` (the file's beginning: at least up to the DATA line). `name` names
//! the input in errors.
PcdHeader parse_pcd_header(std::string_view bytes, const std::string& name);

//! The header of `file`, after checking that the file holds the data it announces (binary: every point;
//! binary_compressed: the size words and the compressed block; ascii: the header alone).
PcdHeader check_pcd_file(const std::filesystem::path& file);

}  // namespace mmt::controlled
