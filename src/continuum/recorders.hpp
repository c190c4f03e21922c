#pragma once
// What a `liquefy continuum` run writes besides its checkpoints: recorder columns and their
// samples (history.csv), VTK snapshots of the whole field, and the statistics and response
// spectra computed from the recorded series at the end of the run.

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "continuum/case_reader.hpp"
#include "continuum/model.hpp"
#include "io/csv.hpp"

namespace liquefy::continuum {

/// The columns a recorder of this kind writes, without the "<recorder>." prefix, each with its
/// meaning (history.csv; `liquefy columns`, docs/results.md).
const std::vector<io::ColumnDoc>& recorder_column_docs(RecorderKind kind);

/// The names of recorder_column_docs(kind).
const std::vector<std::string>& recorder_columns(RecorderKind kind);

/// history.csv columns: time_s, stage, then "<recorder>.<column>" for every recorder.
std::vector<std::string> history_columns(const std::vector<Recorder>& recorders);

/// Appends the recorder's current values to `row` (in recorder_columns order, then its state
/// variables).
void sample(const Model& model, const Recorder& r, std::vector<double>& row);

/// One VTK snapshot of the whole grid.
void write_vtk(const Model& model, const std::filesystem::path& path);

/// Every recorded row (time and the history.csv values).
struct Series {
  std::vector<double> time;
  std::vector<std::vector<double>> rows;
};

/// Zero crossings per second / 2 of a series (NaN with fewer than 3 crossings).
double zero_crossing_frequency(const std::vector<double>& time, const std::vector<double>& v);

/// Rows [begin, end) of a Series (one stage's rows).
struct RowRange {
  std::size_t begin = 0;
  std::size_t end = 0;
};

/// `<prefix><column>.final|max|min|absmax|time_of_absmax|zero_crossing_frequency_hz` over the
/// rows, into `quantities` (NaN samples skipped; a column without a finite sample gets none).
void add_statistics(const Series& series, const std::vector<std::string>& columns, RowRange rows,
                    const std::string& prefix, std::map<std::string, double>& quantities);

/// One column over the rows as a time series (repeated times skipped).
TimeSeries recorded_series(const Series& series, std::size_t column, RowRange rows);

/// spectra.csv: 5 %-damped S_a (g) of the `inputs` (named accelerations in g, columns
/// `<name>.sa_g` first) and of every node recorder's ax_g over the rows. False (nothing
/// written) when no series has 3 distinct times.
bool write_spectra(const Series& series, const std::vector<std::string>& columns, RowRange rows,
                   const std::vector<std::pair<std::string, TimeSeries>>& inputs,
                   const std::vector<double>& periods, const std::filesystem::path& path);

}  // namespace liquefy::continuum
