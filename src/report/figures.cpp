#include "grindforce/report/figures.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <thread>

#include "gnuplot.hpp"
#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/trace_csv.hpp"

extern char** environ;

namespace grindforce::report {
namespace fs = std::filesystem;
namespace {

// the figures, by file stem
constexpr const char* kFigures[] = {"force", "force-transient", "dx", "gamma"};

}  // namespace

namespace detail {

std::string gp_quote(const fs::path& p) {
  std::string out = "'";
  for (const char c : fs::absolute(p).string()) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string gp_string(std::string_view text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("''") : std::string(1, c == '\n' ? ' ' : c);
  return out + "'";
}

}  // namespace detail

namespace {

using detail::gp_quote;
using detail::gp_string;
using detail::GpFigure;
using detail::render;
using detail::require_gnuplot;

// the colour of a controller's curve: the paper's three laws fixed, others (admittance, tuned sets) from a palette
std::string colour(const std::string& label, std::size_t index) {
  if (label.rfind("dpavic", 0) == 0) return "#2ca02c";
  if (label.rfind("avic", 0) == 0) return "#1f77b4";
  if (label == "cic") return "#d62728";
  constexpr const char* palette[] = {"#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return palette[index % 5];
}

// the first time any run touches the surface, and the last time of the runs
std::pair<double, double> contact_and_end(const std::vector<sim::Trace>& traces) {
  double first = 1e300, end = 0.0;
  for (const auto& tr : traces) {
    for (std::size_t k = 0; k < tr.size(); ++k)
      if (tr.f_contact[k] > 0.0) {
        first = std::min(first, tr.t[k]);
        break;
      }
    if (tr.size() > 0) end = std::max(end, tr.t.back());
  }
  return {first > end ? 0.0 : first, end};
}

}  // namespace

namespace detail {
namespace {

// the line a gnuplot prints on its stdout when it has drawn a figure, and that figure's error number
constexpr std::string_view kDoneTag = "grindforce-figure-done ";
// what a gnuplot is given after each figure: its answer, from which the figure's error shows
constexpr const char* kDoneCommands =
    "set print '-'\nprint sprintf('grindforce-figure-done %d', GPVAL_ERRNO)\nset print\nreset errors\n";

// a gnuplot reading commands from a pipe and answering on another
struct Gnuplot {
  pid_t pid{0};
  int commands{-1};  // its stdin, ours to write
  int answers{-1};   // its stdout, ours to read
};

// closes a descriptor if it is open
void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// starts a gnuplot on two pipes; throws when it cannot start
Gnuplot start_gnuplot() {
  int in[2] = {-1, -1}, out[2] = {-1, -1};
  const auto refuse = [](int error) {
    return std::runtime_error(std::string("cannot start gnuplot: ") + std::strerror(error));
  };
  if (::pipe2(in, O_CLOEXEC) != 0) throw refuse(errno);
  if (::pipe2(out, O_CLOEXEC) != 0) {
    const int error = errno;
    ::close(in[0]);
    ::close(in[1]);
    throw refuse(error);
  }
  // the child's ends become its stdin and stdout (dup2 clears their close-on-exec)
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  char arg0[] = "gnuplot";
  char* argv[] = {arg0, nullptr};
  Gnuplot g;
  const int spawned = posix_spawnp(&g.pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(in[0]);
  ::close(out[1]);
  g.commands = in[1];
  g.answers = out[0];
  if (spawned != 0) {
    close_fd(g.commands);
    close_fd(g.answers);
    throw std::runtime_error("cannot start gnuplot");
  }
  return g;
}

// waits for a gnuplot; true when it exited with status 0
bool gnuplot_succeeded(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// writes all of `text` to a pipe; false when the reader has gone
bool send(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// reads a gnuplot's answers up to the next done line; its error number, or -1 when it has gone first
int await_done(int fd, std::string& pending) {
  for (;;) {
    // a whole line already read: the done line, or anything else (skipped)
    if (const auto eol = pending.find('\n'); eol != std::string::npos) {
      const std::string line = pending.substr(0, eol);
      pending.erase(0, eol + 1);
      if (line.rfind(kDoneTag, 0) == 0) return std::atoi(line.c_str() + kDoneTag.size());
      continue;
    }
    char chunk[256];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return -1;
    pending.append(chunk, static_cast<std::size_t>(n));
  }
}

// one figure's commands for a gnuplot: its staged PNG, then its staged SVG
std::string figure_commands(const GpPlacedFigure& placed, const std::string& stage) {
  const GpFigure& f = placed.figure;
  const fs::path png = placed.dir / (f.stem + ".png" + stage), svg = placed.dir / (f.stem + ".svg" + stage);
  return fmt::format(
      "reset\nset datafile separator ','\nset grid\nset key top right box opaque\n"
      "set terminal pngcairo size {0},{1} enhanced font 'Sans,13'\nset output {2}\n{4}\nunset multiplot\n"
      "set terminal svg size {0},{1} dynamic enhanced font 'Sans,13'\nset output {3}\n{4}\nunset multiplot\n"
      "unset output\n",
      f.width, f.height, gp_quote(png), gp_quote(svg), f.commands);
}

// draws the figures through `processes` gnuplots at once, each fed the next figure when it has drawn
// its last; throws naming the first figure that failed once every gnuplot has ended
void run_gnuplots(const std::vector<GpPlacedFigure>& figures, std::size_t processes, const std::string& stage) {
  // started together from this thread, each registered so that a signal while they draw ends it before
  // the staged figures are removed; every started one waited for, also when a later one cannot start
  std::vector<Gnuplot> gnuplots;
  std::vector<std::unique_ptr<io::SignalChild>> children;
  std::string failed;
  for (std::size_t i = 0; i < processes; ++i) {
    try {
      gnuplots.push_back(start_gnuplot());
    } catch (const std::exception& e) {
      failed = e.what();
      break;
    }
    children.push_back(std::make_unique<io::SignalChild>(gnuplots.back().pid));
  }
  // one thread a gnuplot, taking figures in turn until none is left or one has failed; a gnuplot that
  // has gone makes its writes fail (its SIGPIPE blocked in that thread) rather than end this process
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{!failed.empty()};
  std::vector<std::string> errors(figures.size());
  const auto feed = [&](Gnuplot& g) {
    sigset_t pipe_signal;
    sigemptyset(&pipe_signal);
    sigaddset(&pipe_signal, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_signal, nullptr);
    std::string pending;
    bool alive = send(g.commands, "set encoding utf8\n");
    // a figure taken is drawn, so every figure before a failed one is: the failure named is always the same
    for (std::size_t i = 0; !stop.load() && (i = next++) < figures.size();) {
      const int error = alive && send(g.commands, figure_commands(figures[i], stage) + kDoneCommands)
                            ? await_done(g.answers, pending)
                            : -1;
      if (error == 0) continue;
      const GpPlacedFigure& f = figures[i];
      errors[i] = fmt::format("gnuplot failed on {}", (f.dir / (f.figure.stem + ".png")).string());
      stop.store(true);
      alive = alive && error > 0;
    }
    close_fd(g.commands);
  };
  std::vector<std::thread> threads;
  for (auto& g : gnuplots) {
    try {
      threads.emplace_back(feed, std::ref(g));
    } catch (const std::system_error& e) {
      // no thread for it: its commands end here, so it exits
      close_fd(g.commands);
      if (threads.empty() && failed.empty()) failed = std::string("cannot draw the figures: ") + e.what();
    }
  }
  for (auto& t : threads) t.join();
  // every gnuplot ended and waited for; the first figure that failed, else a gnuplot's own failure
  for (std::size_t i = 0; i < gnuplots.size(); ++i) {
    close_fd(gnuplots[i].commands);
    close_fd(gnuplots[i].answers);
    if (!gnuplot_succeeded(gnuplots[i].pid) && failed.empty()) failed = "gnuplot failed";
  }
  for (const auto& e : errors)
    if (!e.empty()) throw std::runtime_error(e);
  if (!failed.empty()) throw std::runtime_error(failed);
}

// the files a list of figures produces: each as .png and .svg
std::vector<fs::path> outputs_of(const std::vector<GpPlacedFigure>& figures) {
  std::vector<fs::path> files;
  for (const auto& f : figures)
    for (const char* ext : {".png", ".svg"}) files.push_back(f.dir / (f.figure.stem + ext));
  return files;
}

}  // namespace

void require_gnuplot() {
  if (!gnuplot_available())
    throw std::runtime_error(
        "drawing figures needs gnuplot, which is not on PATH: install it with `apt-get install gnuplot-nox` "
        "(or run scripts/install-deps.sh); no figure was drawn, the data files are as written");
}

namespace {

// writes the gnuplot script afresh at `path`, following no symbolic link (a leftover of ours goes first)
void write_script(const fs::path& path, const std::string& script) {
  ::unlink(path.c_str());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot write the gnuplot script: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < script.size()) {
    const ssize_t n = ::write(fd, script.data() + done, script.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const bool closed = ::close(fd) == 0;
  if (done != script.size() || !closed) {
    ::unlink(path.c_str());
    throw std::runtime_error(path.string() + ": cannot write the gnuplot script");
  }
}

// the suffix of this process's staged files
std::string stage_suffix() { return fmt::format(".tmp-{}", static_cast<long>(::getpid())); }

// a data file staged for gnuplot beside the figures: written afresh (following no link), registered
// for removal on a signal, and removed when it goes
class StagedData {
 public:
  // writes `text` at `path`; throws naming the path when it cannot
  StagedData(const fs::path& path, const std::string& text) : path_(path), cleanup_(path) { write_script(path, text); }
  ~StagedData() { ::unlink(path_.c_str()); }
  StagedData(const StagedData&) = delete;
  StagedData& operator=(const StagedData&) = delete;
  // where it is
  const fs::path& path() const noexcept { return path_; }

 private:
  fs::path path_;
  io::SignalCleanup cleanup_;
};

// appends the shortest round-trip decimals of a row's values, comma-separated, and a newline
void append_row(std::string& out, std::initializer_list<double> values) {
  char row[32 * 8];
  char* p = row;
  for (const double v : values) {
    p = std::to_chars(p, row + sizeof row, v).ptr;
    *p++ = ',';
  }
  p[-1] = '\n';
  out.append(row, static_cast<std::size_t>(p - row));
}

// the numbers of a CSV file of `columns` columns after its header line, row after row; empty when
// the file cannot be read or a field is not a number
std::vector<double> read_numbers(const fs::path& path, std::size_t columns) {
  std::vector<double> values;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return values;
  std::string text;
  char chunk[1 << 16];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, f)) > 0;) text.append(chunk, n);
  std::fclose(f);
  // after the header, each field a number followed by ',' or, for the last, a newline
  const char* p = text.data() + std::min(text.find('\n'), text.size());
  const char* const end = text.data() + text.size();
  if (p != end) ++p;
  for (std::size_t c = 0; p < end; c = (c + 1) % columns) {
    double v = 0.0;
    const auto [next, ec] = std::from_chars(p, end, v);
    if (ec != std::errc() || next == end || *next != (c + 1 < columns ? ',' : '\n')) return {};
    values.push_back(v);
    p = next + 1;
  }
  if (values.size() % columns != 0) return {};
  return values;
}

}  // namespace

std::vector<fs::path> render(const std::vector<GpPlacedFigure>& figures, int jobs) {
  // gnuplot, and no figure there that is not a regular file (a link, a device): refused before drawing
  require_gnuplot();
  const auto files = outputs_of(figures);
  for (const auto& target : files) io::refuse_non_regular(target);
  if (figures.empty()) return files;
  // every staged file registered for removal on a signal, and none left over at its name (a link
  // there would make gnuplot write through it)
  const std::string stage = stage_suffix();
  std::vector<std::unique_ptr<io::SignalCleanup>> cleanups;
  for (const auto& target : files) {
    cleanups.push_back(std::make_unique<io::SignalCleanup>(target.string() + stage));
    ::unlink((target.string() + stage).c_str());
  }
  // drawn, then moved into place when every figure is (each target checked again), removed otherwise
  const unsigned wanted = jobs > 0 ? static_cast<unsigned>(jobs) : std::thread::hardware_concurrency();
  const std::size_t processes = std::clamp<std::size_t>(wanted, 1, std::min<std::size_t>(figures.size(), 8));
  try {
    run_gnuplots(figures, processes, stage);
    for (const auto& target : files) io::refuse_non_regular(target);
    for (const auto& target : files) fs::rename(target.string() + stage, target);
  } catch (...) {
    std::error_code ec;
    for (const auto& target : files) fs::remove(target.string() + stage, ec);
    throw;
  }
  return files;
}

std::vector<fs::path> render(const fs::path& out_dir, const std::vector<GpFigure>& figures) {
  std::vector<GpPlacedFigure> placed;
  for (const auto& f : figures) placed.push_back({out_dir, f});
  return render(placed, 0);
}

}  // namespace detail

std::vector<fs::path> figure_files(const fs::path& out_dir) {
  std::vector<fs::path> files;
  for (const char* stem : kFigures)
    for (const char* ext : {".png", ".svg"}) files.push_back(out_dir / (std::string(stem) + ext));
  return files;
}

bool gnuplot_available() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  const std::string dirs(path);
  for (std::size_t start = 0; start <= dirs.size();) {
    const auto colon = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, colon - start)) / "gnuplot";
    if (colon > start && ::access(candidate.c_str(), X_OK) == 0) return true;
    start = colon + 1;
  }
  return false;
}

namespace {

// figures ready to draw, with the data files staged for them (removed when it goes)
struct PreparedFigures {
  std::vector<detail::GpPlacedFigure> figures;
  std::vector<std::unique_ptr<detail::StagedData>> data;
};

// a request's figures and their data; the runs' traces read here
PreparedFigures prepare_runs(const FigureRequest& rq) {
  // the contact transient: from just before the first touch, 1.5 s or 30 % of the run
  std::vector<sim::Trace> traces;
  for (const auto& r : rq.runs) traces.push_back(sim::read_trace_csv(r.trace_csv));
  const auto [contact, end] = contact_and_end(traces);
  const double zoom_lo = std::max(0.0, contact - 0.05);
  const double zoom_hi = std::min(end, zoom_lo + std::min(1.5, 0.3 * end));
  // a Gamma that is zero throughout (CIC only) gets a fixed range instead of an empty one
  double gamma_peak = 0.0;
  for (const auto& tr : traces)
    for (const double v : tr.gamma) gamma_peak = std::max(gamma_peak, std::abs(v));

  // each run's columns as the figures plot them, computed once here rather than by gnuplot per point
  // (the same double operations, so the same figures): t, f_d - band, f_d + band, f_d, f_e,
  // dx [mm], Gamma [mm/s]
  std::vector<std::unique_ptr<detail::StagedData>> data;
  for (std::size_t i = 0; i < traces.size(); ++i) {
    const sim::Trace& tr = traces[i];
    std::string text = "t,f_low,f_high,f_desired,f_contact,dx_mm,gamma_mm\n";
    text.reserve(tr.size() * 7 * 25);
    for (std::size_t k = 0; k < tr.size(); ++k)
      detail::append_row(text, {tr.t[k], tr.f_desired[k] - rq.band, tr.f_desired[k] + rq.band, tr.f_desired[k],
                                tr.f_contact[k], tr.dx[k] * 1000, tr.gamma[k] * 1000});
    data.push_back(std::make_unique<detail::StagedData>(
        rq.out_dir / (fmt::format("figure-data-{}.csv", i) + detail::stage_suffix()), text));
  }
  // the curves of every controller, and the band and f_d under them
  const std::string first = gp_quote(data.front()->path());
  auto curves = [&](const std::string& column) {
    std::string out;
    for (std::size_t i = 0; i < rq.runs.size(); ++i)
      out += fmt::format("{}{} skip 1 using 1:{} with lines lw 2 lc rgb '{}' title {} noenhanced",
                         i == 0 ? "" : ", \\\n  ", gp_quote(data[i]->path()), column, colour(rq.runs[i].label, i),
                         gp_string(rq.runs[i].label));
    return out;
  };
  const std::string band = fmt::format(
      "{0} skip 1 using 1:2:3 with filledcurves fc rgb '#bfe3bf' fs solid 0.5 noborder "
      "title '±{1} N band', \\\n  {0} skip 1 using 1:4 with lines dt 2 lw 2 lc rgb 'black' "
      "title 'f_d (desired)', \\\n  ",
      first, rq.band);
  auto figure = [&](const char* stem, const char* what, const char* ylabel, const std::string& range,
                    const std::string& plot) {
    return GpFigure{stem, 1400, 800,
                    fmt::format("set title {} noenhanced\nset xlabel 'time t [s]'\nset ylabel '{}'\n{}\nplot {}",
                                gp_string(rq.title + ": " + what), ylabel, range, plot)};
  };
  PreparedFigures prepared;
  for (const GpFigure& f :
       {figure("force", "contact force", "contact force f_e [N]", "", band + curves("5")),
        figure("force-transient", "contact transient", "contact force f_e [N]",
               zoom_hi > zoom_lo ? fmt::format("set xrange [{}:{}]", zoom_lo, zoom_hi) : "", band + curves("5")),
        figure("dx", "compensation displacement", "δx, pressing-positive [mm]", "", curves("6")),
        figure("gamma", "adaptation state Γ", "Γ [mm/s]", gamma_peak > 0.0 ? "" : "set yrange [-1:1]", curves("7"))})
    prepared.figures.push_back({rq.out_dir, f});
  prepared.data = std::move(data);
  return prepared;
}

// the process figures of runs and their data; the removal maps read here
PreparedFigures prepare_process(const std::string& title, const std::vector<ProcessSeries>& runs,
                                const fs::path& out_dir) {
  // one heat map per run, its map in mm and um computed once here rather than by gnuplot per point
  // (the same double operations); a file that is not three numbers a row is left to gnuplot as it is
  std::vector<GpFigure> figures;
  std::vector<std::unique_ptr<detail::StagedData>> data;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ProcessSeries& r = runs[i];
    std::string using_ = gp_quote(r.removal_csv) + " skip 1 using ($1*1000):($2*1000):($3*1e6)";
    if (const std::vector<double> map = detail::read_numbers(r.removal_csv, 3); !map.empty()) {
      std::string text = "x_mm,y_mm,depth_um\n";
      text.reserve(map.size() * 25);
      for (std::size_t k = 0; k < map.size(); k += 3)
        detail::append_row(text, {map[k] * 1000, map[k + 1] * 1000, map[k + 2] * 1e6});
      data.push_back(std::make_unique<detail::StagedData>(
          out_dir / (fmt::format("removal-data-{}.csv", i) + detail::stage_suffix()), text));
      using_ = gp_quote(data.back()->path()) + " skip 1 using 1:2:3";
    }
    figures.push_back(
        GpFigure{"removal-" + r.label, 1400, 800,
                 fmt::format("set title {} noenhanced\nset xlabel 'x along the feed [mm]'\nset ylabel 'y across [mm]'\n"
                             "set cblabel 'removed depth [µm]'\nset palette rgbformulae 33,13,10\nset size ratio -1\n"
                             "unset grid\nunset key\nplot {} with image notitle",
                             gp_string(title + " / " + r.label + ": removal map"), using_)});
  }
  // every run's centre line over each other, and their waviness
  auto curves = [&](const std::string& column) {
    std::string out;
    for (std::size_t i = 0; i < runs.size(); ++i)
      out += fmt::format("{}{} skip 1 using ($1*1000):({}) with lines lw 2 lc rgb '{}' title {} noenhanced",
                         i == 0 ? "" : ", \\\n  ", gp_quote(runs[i].profile_csv), column, colour(runs[i].label, i),
                         gp_string(runs[i].label));
    return out;
  };
  figures.push_back(GpFigure{"removal-profile", 1400, 800,
                             fmt::format("set title {} noenhanced\nset xlabel 'x along the feed [mm]'\n"
                                         "set ylabel 'removed depth on the centre line [µm]'\nplot {}",
                                         gp_string(title + ": removal along the centre line"), curves("$2*1e6"))});
  figures.push_back(GpFigure{"waviness", 1400, 800,
                             fmt::format("set title {} noenhanced\nset xlabel 'x along the feed [mm]'\n"
                                         "set ylabel 'waviness profile [µm]'\nplot {}",
                                         gp_string(title + ": waviness (Gaussian band lambda_c to lambda_f)"),
                                         curves("strcol(3) eq '' ? 1/0 : $3*1e6"))});
  PreparedFigures prepared;
  for (auto& f : figures) prepared.figures.push_back({out_dir, std::move(f)});
  prepared.data = std::move(data);
  return prepared;
}

}  // namespace

// one request of a batch: a request's figures, or process figures
struct FigureBatch::Item {
  std::optional<FigureRequest> runs;
  std::string title;
  std::vector<ProcessSeries> process;
  fs::path out_dir;
};

FigureBatch::FigureBatch(int jobs) : jobs_(jobs) {}

FigureBatch::~FigureBatch() = default;

void FigureBatch::add_runs(const FigureRequest& request) {
  require_gnuplot();
  if (request.runs.empty()) throw std::runtime_error(request.out_dir.string() + ": no runs to plot");
  items_.push_back(std::make_unique<Item>(Item{request, {}, {}, {}}));
}

void FigureBatch::add_process(const std::string& title, const std::vector<ProcessSeries>& runs,
                              const std::filesystem::path& out_dir) {
  require_gnuplot();
  if (runs.empty()) throw std::runtime_error(out_dir.string() + ": no process runs to plot");
  items_.push_back(std::make_unique<Item>(Item{std::nullopt, title, runs, out_dir}));
}

std::vector<fs::path> FigureBatch::render() {
  // every request's data read and staged, `jobs` requests at once; the first failure in their order
  const unsigned wanted = jobs_ > 0 ? static_cast<unsigned>(jobs_) : std::thread::hardware_concurrency();
  const std::size_t threads = std::clamp<std::size_t>(wanted, 1, std::max<std::size_t>(items_.size(), 1));
  std::vector<PreparedFigures> prepared(items_.size());
  std::vector<std::exception_ptr> errors(items_.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < items_.size(); i = next++) {
      try {
        const Item& item = *items_[i];
        prepared[i] = item.runs ? prepare_runs(*item.runs) : prepare_process(item.title, item.process, item.out_dir);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> workers;
  for (std::size_t j = 1; j < threads; ++j) {
    // fewer threads when the system has no more to give
    try {
      workers.emplace_back(work);
    } catch (const std::system_error&) {
      break;
    }
  }
  work();
  for (auto& t : workers) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  // then every figure drawn together, the staged data removed after
  std::vector<detail::GpPlacedFigure> figures;
  for (auto& p : prepared)
    for (auto& f : p.figures) figures.push_back(std::move(f));
  items_.clear();
  return detail::render(figures, jobs_);
}

std::vector<fs::path> plot_runs(const FigureRequest& rq) {
  FigureBatch batch;
  batch.add_runs(rq);
  return batch.render();
}

std::vector<fs::path> plot_process(const std::string& title, const std::vector<ProcessSeries>& runs,
                                   const fs::path& out_dir) {
  FigureBatch batch;
  batch.add_process(title, runs, out_dir);
  return batch.render();
}

std::vector<fs::path> plot_calibration(const fs::path& csv, const fs::path& out_dir, const std::string& title) {
  // four panels: force and torque, before and after compensation, against the pose
  const std::string data = gp_quote(csv);
  auto panel = [&](const char* what, int first_column) {
    std::string plot;
    const char* axes[] = {"x", "y", "z"};
    const char* colours[] = {"#d62728", "#2ca02c", "#1f77b4"};
    for (int i = 0; i < 3; ++i)
      plot += fmt::format("{}{} skip 1 using 1:{} with linespoints lw 2 pt 7 ps 0.6 lc rgb '{}' title '{}_{}'",
                          i == 0 ? "" : ", ", data, first_column + i, colours[i], what[0] == 'f' ? "F" : "M", axes[i]);
    return plot;
  };
  const std::string commands = fmt::format(
      "set multiplot layout 2,2 title {0} noenhanced\n"
      "set xlabel 'pose'\nset ylabel 'force [N]'\nset title 'raw force'\nplot {1}\n"
      "set title 'compensated force'\nplot {2}\n"
      "set ylabel 'torque [N m]'\nset title 'raw torque'\nplot {3}\n"
      "set title 'compensated torque'\nplot {4}",
      gp_string(title + ": the wrench before and after gravity and zero-drift compensation"), panel("force", 2),
      panel("force", 8), panel("torque", 5), panel("torque", 11));
  return render(out_dir, {GpFigure{"calibration-wrench", 1400, 900, commands}});
}

std::vector<fs::path> plot_tuning(const fs::path& tune_csv, const fs::path& out_dir, const std::string& title) {
  // the cost and best-so-far columns: the last two of the header (a regular file's first line, at
  // most kMaxHeaderBytes), counted from the file
  constexpr std::size_t kMaxHeaderBytes = 4096;
  std::error_code ec;
  if (!fs::is_regular_file(tune_csv, ec))
    throw std::runtime_error(tune_csv.string() + ": cannot read the tuning candidates (not a regular file)");
  std::ifstream in(tune_csv);
  std::string header(kMaxHeaderBytes, '\0');
  in.getline(header.data(), static_cast<std::streamsize>(header.size()));
  if (!in) throw std::runtime_error(tune_csv.string() + ": cannot read the tuning candidates' header line");
  header.resize(std::char_traits<char>::length(header.c_str()));
  const auto columns = static_cast<int>(std::count(header.begin(), header.end(), ',')) + 1;
  const int cost = columns - 6, best = columns, feasible = columns - 7;
  const std::string data = gp_quote(tune_csv);
  const std::string commands = fmt::format(
      "set title {0} noenhanced\nset xlabel 'candidate'\nset ylabel 'cost (worst plant)'\nset logscale y\n"
      "plot {1} skip 1 using 1:(${2} > 0 ? ${3} : 1/0) with points pt 7 ps 0.5 lc rgb '#9ecae1' title 'feasible "
      "candidate', \\\n  {1} skip 1 using 1:{4} with lines lw 3 lc rgb '#08519c' title 'best so far'",
      gp_string(title + ": convergence"), data, feasible, cost, best);
  return render(out_dir, {GpFigure{"convergence", 1400, 800, commands}});
}

std::vector<fs::path> plot_saved(const fs::path& dir) {
  // the band and the names from a run's metrics.json (0.2 N and the directory's name when absent)
  auto metrics_text = [](const fs::path& metrics) {
    std::error_code ec;
    if (!fs::exists(metrics, ec)) return std::string();
    try {
      return io::read_text_file(metrics, io::kMaxSmallOutputBytes, "metrics file");
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  };
  auto band_of = [&](const fs::path& metrics) {
    const std::string text = metrics_text(metrics);
    const auto at = text.find("\"band_N\": ");
    return at == std::string::npos ? 0.2 : std::strtod(text.c_str() + at + 10, nullptr);
  };
  auto string_of = [&](const fs::path& metrics, const std::string& key, const std::string& fallback) {
    const std::string text = metrics_text(metrics), tag = "\"" + key + "\": \"";
    const auto at = text.find(tag);
    if (at == std::string::npos) return fallback;
    const auto close = text.find('"', at + tag.size());
    return close == std::string::npos ? fallback : text.substr(at + tag.size(), close - at - tag.size());
  };
  // a simulate run: DIR/trace.csv
  if (fs::exists(dir / "trace.csv")) {
    const fs::path metrics = dir / "metrics.json";
    const std::string scenario = string_of(metrics, "scenario", dir.filename().string());
    const std::string controller = string_of(metrics, "controller", "run");
    FigureBatch batch;
    batch.add_runs({scenario, {{controller, dir / "trace.csv"}}, band_of(metrics), dir});
    // and what it left on the plate, when it has a process section
    if (fs::exists(dir / "removal.csv") && fs::exists(dir / "profile.csv"))
      batch.add_process(scenario, {{controller, dir / "removal.csv", dir / "profile.csv"}}, dir);
    return batch.render();
  }
  // a compare run: DIR/<scenario>/<controller>/trace.csv, every scenario's figures drawn together
  FigureBatch batch;
  bool any = false;
  std::vector<fs::path> scenarios;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) scenarios.push_back(e.path());
  std::sort(scenarios.begin(), scenarios.end());
  for (const auto& s : scenarios) {
    FigureRequest rq{s.filename().string(), {}, 0.2, s};
    std::vector<fs::path> runs;
    for (const auto& e : fs::directory_iterator(s))
      if (fs::exists(e.path() / "trace.csv")) runs.push_back(e.path());
    std::sort(runs.begin(), runs.end());
    for (const auto& r : runs) rq.runs.push_back({r.filename().string(), r / "trace.csv"});
    if (rq.runs.empty()) continue;
    rq.band = band_of(runs.front() / "metrics.json");
    batch.add_runs(rq);
    any = true;
    // the process figures of the runs that have their files
    std::vector<ProcessSeries> process;
    for (const auto& r : runs)
      if (fs::exists(r / "removal.csv") && fs::exists(r / "profile.csv"))
        process.push_back({r.filename().string(), r / "removal.csv", r / "profile.csv"});
    if (process.empty()) continue;
    batch.add_process(rq.title, process, s);
  }
  if (!any) throw std::runtime_error(dir.string() + ": no saved run here (no trace.csv)");
  return batch.render();
}

}  // namespace grindforce::report
