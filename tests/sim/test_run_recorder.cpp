// sim/run_recorder.hpp's dataset table, TraceDatasets(): each row records exactly its columns, its
// "recorded by" is what the laws do, and README "HDF5 layout" (found by its heading in README.md or
// docs/*.md) is the same table.
#include "sim/run_recorder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "support/disturbance_fixtures.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;

std::string Join(const std::vector<std::string_view>& parts) {
  std::string out;
  for (const std::string_view p : parts) out += (out.empty() ? "" : ", ") + std::string(p);
  return out;
}

// The README row of one dataset, cell by cell.
std::vector<std::string> ExpectedRow(const TraceDatasetSpec& spec) {
  const std::string shape =
      spec.one_dimensional ? "(N)" : "(N, " + std::to_string(spec.columns.size()) + ")";
  return {"`" + std::string(spec.name) + "`",
          shape,
          std::string(spec.units),
          Join(spec.columns),
          std::string(TraceSourceText(spec.source)),
          std::string(spec.description)};
}

const std::vector<std::string> kHeader = {"dataset", "shape",       "units",
                                          "columns", "recorded by", "holds"};

std::string MarkdownLine(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const std::string& c : cells) out += " " + c + " |";
  return out;
}

std::string Trim(const std::string& s) {
  const std::size_t begin = s.find_first_not_of(' ');
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(' ') - begin + 1);
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line.substr(1));  // after the leading '|'
  std::string cell;
  while (std::getline(in, cell, '|')) cells.push_back(Trim(cell));
  if (!cells.empty() && cells.back().empty()) cells.pop_back();  // after the trailing '|'
  return cells;
}

// The first markdown table after a heading that names "HDF5 layout", in README.md or else in
// docs/*.md (where the README's sections may move). Empty when there is none.
std::vector<std::vector<std::string>> LayoutTable(std::string* where) {
  std::vector<fs::path> files = {fs::path(CRANEBENCH_SOURCE_DIR) / "README.md"};
  const fs::path docs = fs::path(CRANEBENCH_SOURCE_DIR) / "docs";
  for (const fs::directory_entry& e : fs::directory_iterator(docs)) {
    if (e.path().extension() == ".md") files.push_back(e.path());
  }
  for (const fs::path& file : files) {
    std::ifstream in(file);
    std::string line;
    bool under_heading = false;
    std::vector<std::vector<std::string>> rows;
    while (std::getline(in, line)) {
      if (line.starts_with("#")) {
        if (!rows.empty()) break;
        under_heading = line.find("HDF5 layout") != std::string::npos;
      } else if (under_heading && line.starts_with("|")) {
        rows.push_back(Cells(line));
      } else if (!rows.empty()) {
        break;
      }
    }
    if (!rows.empty()) {
      *where = file.string();
      return rows;
    }
  }
  return {};
}

TEST(RunRecorderLayout, TheHdf5LayoutTableOfTheDocsIsTheRecordersTable) {
  std::string expected = MarkdownLine(kHeader) + "\n|---|---|---|---|---|---|\n";
  for (const TraceDatasetSpec& spec : TraceDatasets()) {
    expected += MarkdownLine(ExpectedRow(spec)) + "\n";
  }
  std::string where;
  const std::vector<std::vector<std::string>> rows = LayoutTable(&where);
  ASSERT_FALSE(rows.empty()) << "no table under a heading 'HDF5 layout' in README.md or docs/*.md; "
                                "sim/run_recorder.cpp's table as markdown:\n"
                             << expected;
  ASSERT_EQ(rows.size(), TraceDatasets().size() + 2) << where << " vs the recorder:\n" << expected;
  EXPECT_EQ(rows[0], kHeader) << where;
  for (std::size_t k = 0; k < TraceDatasets().size(); ++k) {
    EXPECT_EQ(rows[k + 2], ExpectedRow(TraceDatasets()[k]))
        << where << ", row " << k + 1 << "; the recorder's table as markdown:\n"
        << expected;
  }
}

TEST(RunRecorderLayout, EachDatasetRecordsExactlyItsColumns) {
  SampleRecord r;
  for (const TraceDatasetSpec& spec : TraceDatasets()) {
    // NaN everywhere: a column left unwritten stays NaN; one sentinel past the end must survive.
    std::vector<double> row(spec.columns.size() + 1, std::numeric_limits<double>::quiet_NaN());
    row.back() = -123.0;
    spec.record(r, row.data());
    for (std::size_t c = 0; c < spec.columns.size(); ++c) {
      EXPECT_FALSE(std::isnan(row[c])) << spec.name << " leaves column " << spec.columns[c];
    }
    EXPECT_EQ(row.back(), -123.0) << spec.name << " writes past its columns";
  }
}

struct Recorded {
  std::vector<TraceDataset> datasets;
};

// Half a second from a swung-out start on sea state 3 with the saturated gains, with a payload
// pulse so that the disturbance channels are not zero either.
Recorded RecordShortRun(ControlLaw law) {
  const Plant plant(
      CraneParameters{}, ShipMotion::SeaState3(),
      test_support::OnePayloadPulse(0.1, 0.2, PulseShape::kRectangular, Vec3(5.0, -5.0, 0.0)));
  ClosedLoopProblem p;
  p.plant = &plant;
  p.law = law;
  p.gains.force_limit_N = 50.0;  // the `paper-saturated` limits: e^{‖σ‖} of the start saturates
  p.gains.k_star_min_N = 0.0;
  p.simulation.duration_s = 0.5;
  p.initial_state << 0.3, 0.0, 0.25, -0.45, 0, 0, 0, 0;
  RunRecorder recorder(1, 501, true);
  const RunOutcome outcome = RunClosedLoop(p, &recorder);
  EXPECT_EQ(outcome.status, RunStatus::kOk) << outcome.reason;
  return {recorder.TakeTrace()};
}

bool Records(TraceSource source, ControlLaw law) {
  switch (source) {
    case TraceSource::kEveryRun:
      return true;
    case TraceSource::kLawSignals:
      return law != ControlLaw::kPassive;
    case TraceSource::kAdaptiveGain:
      return law == ControlLaw::kZhuKhayatiAsmc || law == ControlLaw::kProposedAsmc;
  }
  return false;
}

TEST(RunRecorderLayout, RecordedByIsWhatTheLawsDo) {
  for (const ControlLaw law : {ControlLaw::kPassive, ControlLaw::kNgoHongSmc,
                               ControlLaw::kZhuKhayatiAsmc, ControlLaw::kProposedAsmc}) {
    const Recorded run = RecordShortRun(law);
    ASSERT_EQ(run.datasets.size(), TraceDatasets().size());
    for (const TraceDataset& d : run.datasets) {
      bool any_nonzero = false;
      for (const double v : d.data) any_nonzero = any_nonzero || v != 0.0;
      EXPECT_EQ(any_nonzero, Records(d.spec->source, law))
          << d.spec->name << " in a " << ControlLawName(law) << " run: recorded by '"
          << TraceSourceText(d.spec->source) << "'";
    }
  }
}

}  // namespace
}  // namespace cranebench
