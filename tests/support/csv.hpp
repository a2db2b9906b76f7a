#pragma once
// Reads the nodes' CSV streams (--log DIR) in integration tests: a header line, then rows of numbers.
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace mmt::test {

struct CsvTable {
  std::map<std::string, std::size_t> column;  //!< header name → index
  std::vector<std::vector<double>> rows;
  double at(std::size_t row, const std::string& name) const { return rows[row][column.at(name)]; }
  bool has(const std::string& name) const { return column.count(name) > 0; }
};

//! The table in `path`; empty (no columns) when the file is missing. A row that is cut short (a killed writer's
//! last line) is left out.
inline CsvTable read_csv(const std::string& path) {
  CsvTable t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) t.column.emplace(name, t.column.size());
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
    if (row.size() == t.column.size()) t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace mmt::test
