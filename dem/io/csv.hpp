#pragma once
// Small CSV writer for time series: a header row whose column names carry their unit
// ("time [s]", "mass_flow [kg/s]", "count [-]"), optional '#' comment lines above it
// (pandas: read_csv(path, comment='#')), one row per call, flushed so a crash loses nothing.
#include <fstream>
#include <string>
#include <vector>

namespace burden::dem {

struct CsvColumn {
  std::string name;
  std::string unit;  // "-" for a dimensionless quantity
};

class CsvWriter {
 public:
  /// Creates the parent folders, truncates the file and writes comments and the header.
  CsvWriter(const std::string& path, std::vector<CsvColumn> columns,
            const std::vector<std::string>& comments = {});
  /// Appends one row; throws std::invalid_argument when the column count differs, WriteError
  /// when the file system refuses it.
  void row(const std::vector<double>& values);
  const std::string& path() const { return path_; }
  std::size_t columns() const { return columns_.size(); }

 private:
  void check_stream();
  std::string path_;
  std::vector<CsvColumn> columns_;
  std::ofstream out_;
};

/// "name [unit]", the header cell of a column.
std::string csv_header_cell(const CsvColumn& c);

}  // namespace burden::dem
