#pragma once
// A CSV file as a header and rows of text fields (no quoting: the project's
// CSVs never put commas inside a field), with columns found by name.

#include <filesystem>
#include <string>
#include <vector>

namespace radfmm {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string source;

  // Index of a column; an InputError naming the file when absent.
  size_t column(const std::string& name) const;
};

std::vector<std::string> splitCsvLine(const std::string& line);

// Errors name the file and line (a row with the wrong number of fields).
CsvTable readCsvTable(const std::filesystem::path& file);

}  // namespace radfmm
