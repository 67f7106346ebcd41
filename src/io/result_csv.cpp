#include "io/result_csv.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "io/csv_table.hpp"
#include "core/atomic_file.hpp"

namespace radfmm {

namespace {

constexpr std::array<const char*, 7> kRequiredColumns = {"id",  "cx",  "cy", "cz",
                                                         "r_r", "r_g", "r_b"};

}  // namespace

void writeResultCsv(const std::filesystem::path& out, const Patches& patches,
                    const RgbField& radiosity) {
  writeFileAtomically(out, [&](std::ostream& os) {
    os << "id,cx,cy,cz,nx,ny,nz,area,rho_r,rho_g,rho_b,e_r,e_g,e_b,r_r,r_g,r_b\n";
    std::string line;
    for (Index i = 0; i < patches.size(); ++i) {
      line.clear();
      // 17 significant digits for geometry (round-trips exactly), 10 for
      // values: more than float solutions carry, enough to compare doubles.
      fmt::format_to(std::back_inserter(line),
                     "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
                     "{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n",
                     i, patches.centre(i, 0), patches.centre(i, 1), patches.centre(i, 2),
                     patches.normal(i, 0), patches.normal(i, 1), patches.normal(i, 2),
                     patches.area(i), patches.rho(i, 0), patches.rho(i, 1), patches.rho(i, 2),
                     patches.emission(i, 0), patches.emission(i, 1), patches.emission(i, 2),
                     radiosity(i, 0), radiosity(i, 1), radiosity(i, 2));
      os << line;
    }
  });
}

ResultTable readResultCsv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw InputError(file.string() + ": empty file, expected a header");
  const auto header = splitCsvLine(line);
  std::array<size_t, kRequiredColumns.size()> column{};
  for (size_t c = 0; c < kRequiredColumns.size(); ++c) {
    size_t k = 0;
    while (k < header.size() && header[k] != kRequiredColumns[c]) ++k;
    if (k == header.size()) {
      throw InputError(fmt::format("{}:1: header has no column '{}'", file.string(),
                                   kRequiredColumns[c]));
    }
    column[c] = k;
  }

  std::vector<long> ids;
  std::vector<std::array<double, 6>> rows;
  long lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty()) continue;
    const auto fields = splitCsvLine(line);
    if (fields.size() != header.size()) {
      throw InputError(fmt::format("{}:{}: {} fields, header has {}", file.string(), lineNo,
                                   fields.size(), header.size()));
    }
    std::array<double, 7> v{};
    for (size_t c = 0; c < column.size(); ++c) {
      const std::string& f = fields[column[c]];
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v[c]);
      if (ec != std::errc() || ptr != f.data() + f.size() || !std::isfinite(v[c])) {
        throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a finite number",
                                     file.string(), lineNo, kRequiredColumns[c], f));
      }
    }
    ids.push_back(static_cast<long>(v[0]));
    rows.push_back({v[1], v[2], v[3], v[4], v[5], v[6]});
  }
  ResultTable table;
  table.id = std::move(ids);
  const auto n = static_cast<Index>(rows.size());
  table.centre.resize(n, 3);
  table.radiosity.resize(n, 3);
  for (Index i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      table.centre(i, d) = rows[static_cast<size_t>(i)][static_cast<size_t>(d)];
      table.radiosity(i, d) = rows[static_cast<size_t>(i)][static_cast<size_t>(d + 3)];
    }
  }
  return table;
}

}  // namespace radfmm
