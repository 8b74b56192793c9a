// what a simulation leaves behind: the trace CSV, the metrics JSON and the comparison tables (the
// file batch that writes them is tested in tests/io/test_output_batch.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/trace_csv.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using grindforce::StepMetrics;
using grindforce::sim::ComparisonRow;
using grindforce::sim::ControllerSpec;
using grindforce::sim::Scenario;
using grindforce::sim::Trace;
using grindforce::test::cells_of;
using grindforce::test::count_of;
using grindforce::test::lines_of;

// what a never-settled settling time is
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// a CSV cell read back as a double; fails the test unless the whole cell is one number
double number_of(const std::string& cell) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  EXPECT_TRUE(!cell.empty() && end == cell.c_str() + cell.size()) << "not a number: '" << cell << "'";
  return v;
}

// the bits of a double, to compare values exactly (NaN payloads and the sign of zero included)
std::uint64_t bits_of(double v) { return std::bit_cast<std::uint64_t>(v); }

// a minimal JSON reader: checks the syntax and returns each top-level key's raw value text
class JsonObject {
 public:
  explicit JsonObject(std::string text) : text_(std::move(text)) {
    skip();
    if (peek() != '{') throw std::runtime_error("not a JSON object");
    object(true);
    skip();
    if (pos_ != text_.size()) throw std::runtime_error("text after the JSON object");
  }
  bool has(const std::string& key) const { return values_.contains(key); }
  const std::string& raw(const std::string& key) const { return values_.at(key); }
  std::size_t size() const { return values_.size(); }

 private:
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void skip() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  void expect(char c) {
    skip();
    if (peek() != c) throw std::runtime_error(std::string("expected '") + c + "' at " + std::to_string(pos_));
    ++pos_;
  }
  std::string string() {
    expect('"');
    std::string out;
    while (peek() != '"') {
      if (pos_ >= text_.size()) throw std::runtime_error("unterminated string");
      if (peek() == '\\') {
        out += text_[pos_++];
        if (pos_ >= text_.size()) throw std::runtime_error("unterminated escape");
      }
      out += text_[pos_++];
    }
    ++pos_;
    return out;
  }
  void literal(std::string_view word) {
    if (text_.compare(pos_, word.size(), word) != 0) throw std::runtime_error("bad literal at " + std::to_string(pos_));
    pos_ += word.size();
  }
  void number() {
    const char* begin = text_.c_str() + pos_;
    char* end = nullptr;
    (void)std::strtod(begin, &end);
    if (end == begin) throw std::runtime_error("bad value at " + std::to_string(pos_));
    const std::string_view token(begin, static_cast<std::size_t>(end - begin));
    if (token.find_first_not_of("0123456789+-.eE") != std::string_view::npos)
      throw std::runtime_error("not a JSON number: " + std::string(token));
    pos_ += token.size();
  }
  void value() {
    skip();
    const char c = peek();
    if (c == '{') {
      object(false);
    } else if (c == '[') {
      ++pos_;
      skip();
      if (peek() == ']') {
        ++pos_;
        return;
      }
      while (true) {
        value();
        skip();
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        expect(']');
        return;
      }
    } else if (c == '"') {
      (void)string();
    } else if (c == 't') {
      literal("true");
    } else if (c == 'f') {
      literal("false");
    } else if (c == 'n') {
      literal("null");
    } else {
      number();
    }
  }
  void object(bool top) {
    expect('{');
    skip();
    if (peek() == '}') {
      ++pos_;
      return;
    }
    while (true) {
      skip();
      const std::string key = string();
      expect(':');
      skip();
      const std::size_t start = pos_;
      value();
      if (top) {
        if (values_.contains(key)) throw std::runtime_error("duplicate key " + key);
        values_[key] = text_.substr(start, pos_ - start);
      }
      skip();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      expect('}');
      return;
    }
  }

  std::string text_;
  std::size_t pos_{0};
  std::map<std::string, std::string> values_;
};

// a hand-filled trace of awkward values: thirds, extremes, subnormals, a negative zero
Trace hand_trace() {
  Trace tr;
  tr.t = {0.0, 0.001, 0.002, 1e-3 * 3.0};
  tr.f_desired = {5.0, 5.0, 1.0 / 3.0, -2.0 / 3.0};
  tr.f_reference = {0.0, 0.1, 0.30000000000000004, std::nextafter(1.0, 2.0)};
  tr.f_measured = {-0.006103515625, 1e300, -1e-300, std::numeric_limits<double>::max()};
  tr.f_contact = {0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(), 4.9999999999999991};
  tr.x_reference = {-0.002, -0.002, -0.002, -0.002};
  tr.x_command = {-0.002, -0.00199937716703125, -0.0019876543210987654, 123456789.12345679};
  tr.dx = {0.0, 6.228329687500002e-07, -0.0, 2.5e-17};
  tr.gamma = {0.0, -1.0 / 7.0, 3.141592653589793, -std::numeric_limits<double>::min()};
  tr.delta_b = {777.25, 777.25, 777.25, 777.25};
  return tr;
}

// a step's metrics, hand-filled
StepMetrics step(double overshoot, double settling, double max_err, double rms, double step_time = 0.0) {
  StepMetrics m;
  m.step_time = step_time;
  m.f_initial = 0.0;
  m.f_desired = 5.0;
  m.peak = 5.0 * (1.0 + overshoot / 100.0);
  m.overshoot_pct = overshoot;
  m.settled = !std::isnan(settling);
  m.settling_time = settling;
  m.steady_start = 3.0;
  m.max_abs_error = max_err;
  m.rms_error = rms;
  m.mean_error = -0.01;
  return m;
}

// one comparison row, hand-filled
ComparisonRow row(std::string scenario, std::string controller, const StepMetrics& m,
                  std::optional<double> paper_overshoot, std::optional<double> paper_error, std::size_t faults = 0) {
  ComparisonRow r;
  r.scenario = std::move(scenario);
  r.controller = std::move(controller);
  r.metrics = m;
  r.faults = faults;
  r.paper_overshoot_pct = paper_overshoot;
  r.paper_error_N = paper_error;
  return r;
}

// trace.csv has the exact header, one row of nine cells per sample, and nothing of delta_b
TEST(OutputTraceCsv, HeaderAndOneRowPerSample) {
  const Trace tr = hand_trace();
  std::string csv;
  grindforce::sim::append_trace_csv(tr, csv);
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  const auto lines = lines_of(csv);
  ASSERT_EQ(lines.size(), 1 + tr.size());
  EXPECT_EQ(lines[0], "t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma");
  EXPECT_EQ(lines[0], grindforce::sim::kTraceCsvHeader);
  for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(cells_of(lines[i]).size(), 9u) << lines[i];
  EXPECT_EQ(csv.find("777.25"), std::string::npos);
  EXPECT_EQ(lines[1], "0,5,0,-0.006103515625,0,-0.002,-0.002,0,0");
}

// every number of trace.csv parses back to the very same double
TEST(OutputTraceCsv, NumbersRoundTripBitExactly) {
  const Trace tr = hand_trace();
  std::string csv;
  grindforce::sim::append_trace_csv(tr, csv);
  const auto lines = lines_of(csv);
  ASSERT_EQ(lines.size(), 1 + tr.size());
  const std::vector<const std::vector<double>*> columns{&tr.t,          &tr.f_desired, &tr.f_reference,
                                                        &tr.f_measured, &tr.f_contact, &tr.x_reference,
                                                        &tr.x_command,  &tr.dx,        &tr.gamma};
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const auto cells = cells_of(lines[k + 1]);
    ASSERT_EQ(cells.size(), columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double expected = (*columns[c])[k];
      EXPECT_EQ(bits_of(number_of(cells[c])), bits_of(expected))
          << "row " << k << " column " << c << ": '" << cells[c] << "' is not " << expected;
    }
  }
}

// append_trace_csv appends, and an empty trace is the header alone
TEST(OutputTraceCsv, AppendsAndEmptyTraceIsHeaderOnly) {
  std::string out = "kept\n";
  grindforce::sim::append_trace_csv(Trace{}, out);
  EXPECT_EQ(out, "kept\n" + std::string(grindforce::sim::kTraceCsvHeader) + "\n");
}

// trace.csv written beside the run, row by row as the samples finish and piece by piece into its
// staged file, is the file formatted after the run, byte for byte, once the batch is committed
TEST(OutputTraceCsvStream, GivesTheSameBytesAsAfterTheRun) {
  const grindforce::test::TempDir dir("grindforce-stream-");
  const Scenario s = grindforce::sim::load_scenario("paper-6.1-flat");
  grindforce::sim::Simulation sim(s, *s.find_controller("dpavic"));
  Trace streamed;
  sim.prepare(streamed);
  grindforce::io::OutputBatch batch;
  grindforce::io::StagedFile& file = batch.open(dir.path() / "trace.csv");
  {
    grindforce::sim::TraceCsvStream stream(streamed, file, nullptr);
    sim.run(streamed, stream.progress());
    stream.finish();
  }
  EXPECT_FALSE(file.is_open());
  batch.commit();
  Trace after;
  sim.run(after);
  std::string expected;
  grindforce::sim::append_trace_csv(after, expected);
  EXPECT_GT(expected.size(), 4 * grindforce::sim::TraceCsvStream::kPieceBytes) << "the file was to be written in pieces";
  const std::string csv = grindforce::test::read_bytes(dir.path() / "trace.csv");
  EXPECT_EQ(csv.size(), expected.size());
  EXPECT_TRUE(csv == expected);
}

// the pieces written are put on the disk while the run goes on (once the thread has caught up), so
// the last sync has only the last piece to wait for: with half the run published, a piece is on the
// disk and the rest of the file is not yet
TEST(OutputTraceCsvStream, PutsThePiecesOnTheDiskWhileTheRunGoesOn) {
  const grindforce::test::TempDir dir("grindforce-stream-");
  const Scenario s = grindforce::sim::load_scenario("paper-6.1-flat");
  grindforce::sim::Simulation sim(s, *s.find_controller("dpavic"));
  Trace tr;
  sim.run(tr);
  std::string whole;
  grindforce::sim::append_trace_csv(tr, whole);
  grindforce::io::OutputBatch batch;
  grindforce::io::StagedFile& file = batch.open(dir.path() / "trace.csv");
  grindforce::sim::TraceCsvStream stream(tr, file, nullptr);
  stream.progress().store(tr.size() / 2, std::memory_order_release);
  // the thread's first pieces, waited for (at most 30 s)
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (file.synced_bytes() < static_cast<off_t>(grindforce::sim::TraceCsvStream::kPieceBytes) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_GE(file.synced_bytes(), static_cast<off_t>(grindforce::sim::TraceCsvStream::kPieceBytes));
  EXPECT_LT(file.synced_bytes(), static_cast<off_t>(whole.size() / 2 + grindforce::sim::TraceCsvStream::kPieceBytes));
  // the rest, and then all of it on the disk
  stream.progress().store(tr.size(), std::memory_order_release);
  stream.finish();
  EXPECT_EQ(file.synced_bytes(), static_cast<off_t>(whole.size()));
}

// a run that never published its samples leaves no file to write: finish() says how far it got and
// leaves the files open, so the batch refuses to commit and removes them; a stream whose run threw
// joins its thread on the way out
TEST(OutputTraceCsvStream, RefusesARunThatDidNotFinish) {
  const grindforce::test::TempDir dir("grindforce-stream-");
  Trace tr;
  tr.resize(100);
  {
    grindforce::io::OutputBatch batch;
    grindforce::io::StagedFile& file = batch.open(dir.path() / "trace.csv");
    grindforce::sim::TraceCsvStream stream(tr, file, nullptr);
    stream.progress().store(40);
    try {
      stream.finish();
      FAIL() << "an unfinished run was accepted";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("40 of 100"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(file.is_open());
    EXPECT_THROW(batch.commit(), std::runtime_error);
  }
  {
    grindforce::io::OutputBatch batch;
    const grindforce::sim::TraceCsvStream abandoned(tr, batch.open(dir.path() / "trace.csv"), nullptr);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// metrics.json is valid JSON with the required keys and the first step's figures
TEST(OutputMetricsJson, HasTheRequiredKeys) {
  const Scenario s = grindforce::sim::load_scenario("paper-6.1-flat");
  const ControllerSpec& c = *s.find_controller("dpavic");
  const std::string json = grindforce::sim::metrics_json(s, c, {step(12.5, 0.679, 0.25, 0.125)}, 3);
  const JsonObject obj(json);
  EXPECT_EQ(obj.raw("scenario"), "\"paper-6.1-flat\"");
  EXPECT_EQ(obj.raw("controller"), "\"dpavic\"");
  EXPECT_EQ(obj.raw("law"), "\"dpavic\"");
  EXPECT_EQ(obj.raw("overshoot_pct"), "12.5");
  EXPECT_EQ(obj.raw("settling_time_s"), "0.679");
  EXPECT_EQ(obj.raw("max_abs_error_N"), "0.25");
  EXPECT_EQ(obj.raw("rms_error_N"), "0.125");
  EXPECT_EQ(obj.raw("mean_error_N"), "-0.01");
  EXPECT_EQ(obj.raw("faults"), "3");
  ASSERT_TRUE(obj.has("steps"));
  EXPECT_EQ(count_of(obj.raw("steps"), "\"step_time_s\""), 1u);
}

// a settling time that never came is null, never nan
TEST(OutputMetricsJson, NaNSettlingTimeIsNull) {
  const Scenario s = grindforce::sim::load_scenario("paper-6.1-flat");
  const ControllerSpec& c = *s.find_controller("cic");
  const std::string json = grindforce::sim::metrics_json(s, c, {step(40.0, kNaN, 0.5, 0.3)}, 0);
  const JsonObject obj(json);
  EXPECT_EQ(obj.raw("settling_time_s"), "null");
  EXPECT_EQ(obj.raw("controller"), "\"cic\"");
  EXPECT_NE(obj.raw("steps").find("\"settled\": false"), std::string::npos);
  EXPECT_EQ(json.find("nan"), std::string::npos);
  EXPECT_EQ(json.find("inf"), std::string::npos);
}

// every step appears in the steps array, the top level reporting the first
TEST(OutputMetricsJson, EveryStepIsListed) {
  const Scenario s = grindforce::sim::load_scenario("paper-2-ntd");
  const ControllerSpec& c = *s.find_controller("cic_ntd");
  const std::string json =
      grindforce::sim::metrics_json(s, c, {step(0.5, 0.159, 0.19, 0.07), step(0.25, 0.137, 0.2, 0.12, 2.0)}, 0);
  const JsonObject obj(json);
  EXPECT_EQ(obj.raw("overshoot_pct"), "0.5");
  EXPECT_EQ(obj.raw("settling_time_s"), "0.159");
  EXPECT_EQ(count_of(obj.raw("steps"), "\"step_time_s\""), 2u);
  EXPECT_NE(obj.raw("steps").find("\"step_time_s\": 2"), std::string::npos);
  EXPECT_NE(obj.raw("steps").find("\"overshoot_pct\": 0.25"), std::string::npos);
}

// names JSON reserves characters in are escaped
TEST(OutputMetricsJson, StringsAreEscaped) {
  Scenario s = grindforce::sim::load_scenario("paper-6.1-flat");
  s.name = "a \"quoted\\\" name\n";
  ControllerSpec c = *s.find_controller("dpavic");
  c.name = "tab\there";
  const std::string json = grindforce::sim::metrics_json(s, c, {step(1.0, 0.5, 0.1, 0.05)}, 0);
  const JsonObject obj(json);
  EXPECT_EQ(obj.raw("scenario"), "\"a \\\"quoted\\\\\\\" name\\u000a\"");
  EXPECT_EQ(obj.raw("controller"), "\"tab\\u0009here\"");
}

// compare.csv has the exact header and leaves empty the cells the paper or the run has nothing for
TEST(OutputComparisonCsv, HeaderRowsAndEmptyCells) {
  const std::vector<ComparisonRow> rows{
      row("paper-6.1-flat", "cic", step(34.5, 0.585, 0.053, 0.0425), 34.31, 0.409),
      row("paper-2-ntd", "cic@2s", step(5.625, 0.053, 0.199, 0.121, 2.0), 5.0, std::nullopt),
      row("paper-5-stiffness", "avic", step(80.5, kNaN, 0.75, 0.5), std::nullopt, std::nullopt),
  };
  const std::string csv = grindforce::sim::comparison_csv(rows);
  const auto lines = lines_of(csv);
  ASSERT_EQ(lines.size(), 1 + rows.size());
  EXPECT_EQ(lines[0],
            "scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,paper_overshoot_pct,"
            "paper_error_N");
  EXPECT_EQ(lines[1], "paper-6.1-flat,cic,34.5,0.585,0.053,0.0425,34.31,0.409");
  EXPECT_EQ(lines[2], "paper-2-ntd,cic@2s,5.625,0.053,0.199,0.121,5,");
  EXPECT_EQ(lines[3], "paper-5-stiffness,avic,80.5,,0.75,0.5,,");
  for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_EQ(cells_of(lines[i]).size(), 8u);
  EXPECT_EQ(grindforce::sim::comparison_csv({}), lines[0] + "\n");
}

// a disturbance's peak gets a column of its own where a row's plant has one, empty for the others
TEST(OutputComparison, ADisturbancesPeakHasItsOwnColumn) {
  StepMetrics disturbed = step(1.29, 0.955, 0.197, 0.088);
  disturbed.disturbance_start = 3.0;
  disturbed.disturbance_peak_pct = 3.27;
  const std::vector<ComparisonRow> rows{
      row("paper-6.1-flat", "cic", step(34.5, 0.585, 0.053, 0.0425), 34.31, 0.409),
      row("panda-5-stiffness", "dpavic", disturbed, std::nullopt, 0.2),
  };
  const auto lines = lines_of(grindforce::sim::comparison_csv(rows));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0],
            "scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,paper_overshoot_pct,"
            "paper_error_N,disturbance_peak_pct");
  EXPECT_EQ(lines[1], "paper-6.1-flat,cic,34.5,0.585,0.053,0.0425,34.31,0.409,");
  EXPECT_EQ(lines[2], "panda-5-stiffness,dpavic,1.29,0.955,0.197,0.088,,0.2,3.27");
  const std::string md = grindforce::sim::comparison_markdown(rows);
  EXPECT_EQ(count_of(md, "disturbance peak %"), 1u) << md;
  EXPECT_NE(md.find("| dpavic | 1.29 | 0.955 | 0.197 | 0.088 |  | 0.200 | 3.27 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 34.31 | 0.409 |\n"), std::string::npos) << md;  // no column where there is none
  const Scenario s = grindforce::sim::load_scenario("panda-5-stiffness");
  const JsonObject obj(grindforce::sim::metrics_json(s, *s.find_controller("dpavic"), {disturbed}, 0));
  EXPECT_EQ(obj.raw("disturbance_peak_pct"), "3.27");
  EXPECT_NE(obj.raw("steps").find("\"disturbance_start_s\": 3"), std::string::npos);
}

// compare.md has one table per scenario, in row order, and spells out what never settled
TEST(OutputComparisonMarkdown, OneTablePerScenario) {
  const std::vector<ComparisonRow> rows{
      row("paper-2-ntd", "cic", step(9.25, 0.1, 0.194, 0.075), 18.57, std::nullopt),
      row("paper-2-ntd", "cic@2s", step(5.625, 0.053, 0.199, 0.121, 2.0), 5.0, std::nullopt),
      row("paper-6.2-slope", "avic", step(80.5, kNaN, 0.016, 0.0056), 12.45, 0.247, 4),
  };
  const std::string md = grindforce::sim::comparison_markdown(rows);
  EXPECT_EQ(count_of(md, "## "), 2u);
  const auto first = md.find("## paper-2-ntd");
  const auto second = md.find("## paper-6.2-slope");
  ASSERT_NE(first, std::string::npos);
  ASSERT_NE(second, std::string::npos);
  EXPECT_LT(first, second);
  EXPECT_EQ(count_of(md, "| controller |"), 2u);
  EXPECT_NE(md.find("| cic | 9.25 | 0.100 | 0.194 | 0.075 | 18.57 |  |"), std::string::npos) << md;
  EXPECT_NE(md.find("| avic (4 faults) | 80.50 | never |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 12.45 | 0.247 |"), std::string::npos) << md;
}

// compare_scenario gives one row per controller and step, with the paper's figures beside them
TEST(OutputCompareScenario, RowsPerControllerAndStep) {
  const Scenario s = grindforce::sim::load_scenario("paper-2-ntd");
  const auto rows = grindforce::sim::compare_scenario(s);
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string> names{"cic", "cic@2s", "cic_ntd", "cic_ntd@2s"};
  const std::vector<double> paper{18.57, 5.0, 0.25, 0.2};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(names[i]);
    EXPECT_EQ(rows[i].scenario, "paper-2-ntd");
    EXPECT_EQ(rows[i].controller, names[i]);
    ASSERT_TRUE(rows[i].paper_overshoot_pct.has_value());
    EXPECT_EQ(*rows[i].paper_overshoot_pct, paper[i]);
    EXPECT_FALSE(rows[i].paper_error_N.has_value());
    EXPECT_EQ(rows[i].metrics.step_time, i % 2 == 0 ? 0.0 : 2.0);
    EXPECT_EQ(rows[i].metrics.f_desired, i % 2 == 0 ? 3.0 : 5.0);
    EXPECT_TRUE(std::isfinite(rows[i].metrics.rms_error));
    EXPECT_EQ(rows[i].faults, 0u);
  }
  EXPECT_GT(rows[0].metrics.overshoot_pct, rows[2].metrics.overshoot_pct);
}

}  // namespace
