#include "dem/io/csv.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "dem/core/types.hpp"
#include "dem/io/atomic_file.hpp"

namespace burden::dem {

std::string csv_header_cell(const CsvColumn& c) {
  return fmt::format("{} [{}]", c.name, c.unit.empty() ? "-" : c.unit);
}

CsvWriter::CsvWriter(const std::string& path, std::vector<CsvColumn> columns,
                     const std::vector<std::string>& comments)
    : path_(path), columns_(std::move(columns)) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  out_.open(path, std::ios::trunc);
  if (!out_)
    throw WriteError(fmt::format("{}: cannot open for writing: {}", path, std::strerror(errno)));
  for (const auto& c : comments) out_ << "# " << c << '\n';
  for (std::size_t k = 0; k < columns_.size(); ++k)
    out_ << (k ? "," : "") << csv_header_cell(columns_[k]);
  out_ << '\n';
  out_.flush();
  check_stream();
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument(fmt::format("{}: row has {} values, the header {} columns",
                                            path_, values.size(), columns_.size()));
  std::string line;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k) line += ',';
    // Shortest representation that reads back to the same double.
    line += fmt::format("{}", values[k]);
  }
  out_ << line << '\n';
  out_.flush();
  check_stream();
}

void CsvWriter::check_stream() {
  // The stream sets failbit when the file system refuses bytes (disk full, size limit).
  if (!out_) throw WriteError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
}

}  // namespace burden::dem
