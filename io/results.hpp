#pragma once
/// @file results.hpp
/// The run folder of a laboratory test: `results.h5` (time series, crack catalogue, snapshots,
/// the scene and build as attributes), `series.csv` (the same time series), one XDMF file per
/// snapshot that ParaView opens, and `summary.json`.
///
/// HDF5 LAYOUT of results.h5 (all datasets carry a string attribute `unit`, "" when dimensionless)
/// - root attributes: `scene` (scene text), `build`, `protocol` ("ucs", "brazilian", ...),
///   `format` = "gbm-results-1".
/// - /series/<name>: one 1-D float64 dataset per column, chunked and extendible, all of the same
///   length (one entry per record), in the column order of the constructor (attribute `order` on
///   /series lists the names comma-separated).
/// - /cracks/: extendible 1-D datasets, one entry per broken sub-contact, in the order they broke:
///   `sub_contact` (uint32), `cycle` (int64), `time` (float64, s: mechanical), `real_time`
///   (float64, s: the creep clock, 0 in a test without one), `mode` (uint8: 1 = tension,
///   2 = shear), `x`, `y`, `z` (float64, m: the crack centre when it broke), `nx`, `ny`, `nz`
///   (unit normal), `area` (float64, m2), `axial_strain` (float64: the test's strain when it
///   broke).
/// - /snapshots/<name>/ with attributes `cycle` (int64), `time` (s), `label` (free text, e.g.
///   "50 % of peak, pre-peak"): `points` (n x 3 float64, m, current positions), `displacement`
///   (n x 3, m), `zones` (z x 4 uint32 point ids), `zone_grain` (z, uint32), in a mineral
///   specimen `zone_mineral` (z, uint8: the index of the zone's mineral), `zone_stress` (z x 6,
///   Pa, tension-positive, columns xx, yy, zz, xy, yz, zx), `crack_vertices` (3c x 3, m: three
///   vertices per crack triangle), `crack_mode` (c, uint8), `crack_time` (c, float64, s), with
///   sub-grains `crack_kind` (c, uint8: 0 intergranular, 1 intragranular, 2 transgranular),
///   `crack_triangles` (c x 3 uint32 = 0, 1, 2, 3, ...: the implicit triangles of crack_vertices,
///   for the XDMF topology). The XDMF file picks the stress columns by HDF5 hyperslabs.
///
/// DURABILITY: every append_* call ends with H5Fflush and a flush of series.csv, so a run that is
/// killed leaves results.h5 readable with every record appended before the kill. summary.json is
/// written to a temporary name and renamed. XDMF files are written after their snapshot's data.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace gbm::io {

/// One column of the time series.
struct SeriesColumn {
  std::string name;  ///< dataset name and CSV header, e.g. "axial_stress"
  std::string unit;  ///< e.g. "Pa"; "" when dimensionless
};

/// Cracks appended in one call (columns of equal length; see /cracks in the layout).
struct CrackRows {
  std::vector<std::uint32_t> sub_contact;
  std::vector<std::int64_t> cycle;
  std::vector<double> time;
  std::vector<double> real_time;
  std::vector<std::uint8_t> mode;
  std::vector<double> x, y, z;
  std::vector<double> nx, ny, nz;
  std::vector<double> area;
  std::vector<double> axial_strain;
  std::size_t size() const { return sub_contact.size(); }
};

/// A snapshot of the specimen (see /snapshots in the layout). Spans must outlive the call.
struct SnapshotView {
  std::string name;   ///< group name and XDMF file stem: snapshot_<name>.xdmf
  std::string label;  ///< free text
  std::int64_t cycle = 0;
  double time = 0;
  std::span<const double> x, y, z;     ///< current positions (m), one per grid point
  std::span<const double> ux, uy, uz;  ///< displacements (m)
  std::span<const std::uint32_t> n0, n1, n2, n3;
  std::span<const std::uint32_t> zone_grain;
  /// Each zone's mineral (an index into the scene's [[minerals.mineral]]), a mineral specimen's;
  /// empty otherwise (then no zone_mineral dataset and no "mineral" attribute is written).
  std::span<const std::uint8_t> zone_mineral;
  std::span<const double> sxx, syy, szz, sxy, syz, szx;  ///< zone stress (Pa)
  std::span<const double> crack_vertices;                ///< 9 per crack: 3 vertices x (x, y, z)
  std::span<const std::uint8_t> crack_mode;              ///< 1 tension, 2 shear
  std::span<const double> crack_time;                    ///< (s)
  /// In a specimen of sub-grains, each crack's monitor::CrackKind (0 intergranular, 1
  /// intragranular, 2 transgranular); empty otherwise (no crack_kind dataset or attribute).
  std::span<const std::uint8_t> crack_kind;
};

/// Writes a run folder. Not thread-safe; one writer per folder.
class ResultsWriter {
 public:
  /// Creates DIR (and parents) and opens DIR/results.h5 and DIR/series.csv (truncating old ones),
  /// writes the root attributes and the empty series and crack datasets.
  /// @throws std::runtime_error naming the path when the folder or files cannot be written;
  ///   std::invalid_argument for a column name that is repeated or not a valid snapshot name.
  ResultsWriter(const std::string& dir, std::vector<SeriesColumn> columns,
                const std::string& scene_text, const std::string& build,
                const std::string& protocol);
  ~ResultsWriter();  ///< closes the files (calls close() when not yet closed, without throwing)
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// Appends one record (values in column order) to /series and to series.csv, then flushes both.
  /// @throws std::invalid_argument when row.size() differs from the column count;
  ///   std::runtime_error when writing fails.
  void append(std::span<const double> row);
  /// Appends cracks to /cracks, then flushes.
  /// @throws std::invalid_argument when the columns of `rows` differ in length.
  void append_cracks(const CrackRows& rows);
  /// Writes /snapshots/<name> and DIR/snapshot_<name>.xdmf (zones as tetrahedra with stress,
  /// grain id and displacement; cracks as triangles with mode and time), then flushes.
  /// @throws std::invalid_argument for a name already written, a name that is empty, starts with
  ///   '.' or holds characters other than letters, digits and `_ - . +`, inconsistent span sizes
  ///   or a zone referring to a missing point.
  void write_snapshot(const SnapshotView& s);
  /// Closes results.h5 and series.csv. Further append and write calls throw std::logic_error;
  /// close() again does nothing.
  void close();

  const std::string& dir() const;
  std::size_t records() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A value of summary.json.
using SummaryValue = std::variant<double, std::int64_t, std::string, bool>;

/// Writes DIR/summary.json with nlohmann/json (an object with the entries in the given order;
/// strings escaped, invalid UTF-8 replaced; doubles rounded to 6
/// significant digits, non-finite doubles as null), via a temporary file and a rename.
/// @throws std::runtime_error naming the path when writing fails.
void write_summary(const std::string& dir,
                   const std::vector<std::pair<std::string, SummaryValue>>& entries);

}  // namespace gbm::io
