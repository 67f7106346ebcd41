#include "io/csv_table.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace radfmm {

size_t CsvTable::column(const std::string& name) const {
  for (size_t k = 0; k < header.size(); ++k) {
    if (header[k] == name) return k;
  }
  throw InputError(fmt::format("{}:1: header has no column '{}'", source, name));
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

CsvTable readCsvTable(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  CsvTable table;
  table.source = file.string();
  std::string line;
  if (!std::getline(in, line)) throw InputError(file.string() + ": empty file, expected a header");
  table.header = splitCsvLine(line);
  long lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty()) continue;
    auto fields = splitCsvLine(line);
    if (fields.size() != table.header.size()) {
      throw InputError(fmt::format("{}:{}: {} fields, header has {}", file.string(), lineNo,
                                   fields.size(), table.header.size()));
    }
    table.rows.push_back(std::move(fields));
  }
  return table;
}

}  // namespace radfmm
