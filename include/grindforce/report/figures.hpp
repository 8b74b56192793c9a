#pragma once
//! \file figures.hpp
//! \brief Figures of runs, rendered by gnuplot: the contact force against f_d with the +-band
//! shaded, a zoom on the contact transient, the compensation displacement dx and Gamma.
//!
//! Each figure is written as PNG (1400x800 px) and SVG next to the run's data. gnuplot is driven by
//! generated commands over a pipe; its outputs are staged and renamed into place, so a figure is
//! whole or absent.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace grindforce::report {

//! One curve of a figure: a trace.csv and the legend label of its controller.
struct RunSeries {
  std::string label;                //!< legend label (the controller's name)
  std::filesystem::path trace_csv;  //!< its trace.csv
};

//! What a set of figures shows.
struct FigureRequest {
  std::string title;              //!< the scenario's name, used in every title
  std::vector<RunSeries> runs;    //!< one curve per controller
  double band{0.2};               //!< half-width of the shaded band around f_d [N]
  std::filesystem::path out_dir;  //!< where the figures go
};

//! The figure files a request produces, in order: force, force-transient, dx, gamma (each .png and .svg).
std::vector<std::filesystem::path> figure_files(const std::filesystem::path& out_dir);

//! True when a `gnuplot` executable is on PATH.
bool gnuplot_available();

//! Renders the figures; throws std::runtime_error when gnuplot is missing (saying what to install)
//! or fails. Returns the files written.
std::vector<std::filesystem::path> plot_runs(const FigureRequest& request);

//! One run's process files (`process:` scenarios): its removal map and centre-line profile.
struct ProcessSeries {
  std::string label;                  //!< legend label (the controller's name)
  std::filesystem::path removal_csv;  //!< its removal.csv (x_m,y_m,depth_m)
  std::filesystem::path profile_csv;  //!< its profile.csv (x_m,depth_m,waviness_m)
};

//! The process figures of runs into `out_dir`: each run's removal map as a heat map
//! (removal-<label>.png/.svg, depth in um over the plate in mm), then the centre-line removal
//! profiles of every run over each other (removal-profile) and their waviness profiles (waviness).
//! Needs gnuplot; returns the files written.
std::vector<std::filesystem::path> plot_process(const std::string& title, const std::vector<ProcessSeries>& runs,
                                                const std::filesystem::path& out_dir);

//! Figures of several requests drawn together, their gnuplots shared among all of them so that every
//! processor draws until the last figure is done. Nothing is read or drawn before render().
class FigureBatch {
 public:
  //! A batch drawn by `jobs` gnuplots at once (0: one per processor; at most 8, and one per figure),
  //! its data read by as many threads.
  explicit FigureBatch(int jobs = 0);
  //! Forgets what was not rendered.
  ~FigureBatch();
  //! Not copyable.
  FigureBatch(const FigureBatch&) = delete;
  //! Not assignable.
  FigureBatch& operator=(const FigureBatch&) = delete;
  //! Adds the figures plot_runs() draws for `request`; throws std::runtime_error as it does when
  //! gnuplot is missing or the request has no runs.
  void add_runs(const FigureRequest& request);
  //! Adds the figures plot_process() draws; throws std::runtime_error as it does.
  void add_process(const std::string& title, const std::vector<ProcessSeries>& runs,
                   const std::filesystem::path& out_dir);
  //! Draws every figure added, the same files whatever `jobs`: all of them in place, or (throwing
  //! std::runtime_error naming the first figure that failed) none. Returns the files written, in the
  //! order added; the batch is empty after.
  std::vector<std::filesystem::path> render();

 private:
  struct Item;
  int jobs_;
  std::vector<std::unique_ptr<Item>> items_;
};

//! The paper's Figure 8 for a calibration: the raw and the compensated force and torque per pose,
//! from a CSV with columns pose, fx, fy, fz, mx, my, mz (raw), then the same six compensated
//! (io::calibration_wrench_csv). Writes calibration-wrench.png and .svg (1400x900) in `out_dir`.
std::vector<std::filesystem::path> plot_calibration(const std::filesystem::path& csv,
                                                    const std::filesystem::path& out_dir, const std::string& title);

//! Draws a tuning run's convergence from its tune.csv into `out_dir`: every feasible candidate's cost
//! and the best so far, against the candidate's index (convergence.png/.svg). Needs gnuplot.
std::vector<std::filesystem::path> plot_tuning(const std::filesystem::path& tune_csv,
                                               const std::filesystem::path& out_dir, const std::string& title);

//! Draws again the figures of a saved run: DIR of `simulate` (DIR/trace.csv) or of `compare`
//! (DIR/<scenario>/<controller>/trace.csv), with the process figures where a run has removal.csv and
//! profile.csv, all drawn together (FigureBatch): every figure in place, or none. Returns the files
//! written; throws std::runtime_error when DIR holds no run.
std::vector<std::filesystem::path> plot_saved(const std::filesystem::path& dir);

}  // namespace grindforce::report
