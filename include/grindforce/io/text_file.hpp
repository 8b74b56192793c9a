#pragma once
//! \file text_file.hpp
//! \brief Bounded reads of the files a user names: a regular file, at most a stated size, or an error.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace grindforce::io {

//! One mebibyte [bytes].
inline constexpr std::size_t kMiB = std::size_t{1} << 20;

//! The largest runtime config (`run`, `sim-server`) read [bytes]; a config is a few KB.
inline constexpr std::size_t kMaxConfigBytes = kMiB;

//! The largest override file (`--set-file`, tuned.yaml) read [bytes]; tuned.yaml is under 1 KB.
inline constexpr std::size_t kMaxOverrideFileBytes = kMiB;

//! The largest calibration YAML read [bytes]; a calibration is under 2 KB.
inline constexpr std::size_t kMaxCalibrationBytes = kMiB;

//! The largest pose CSV read (`calibrate`) [bytes]: about 10^5 poses of 100 bytes each.
inline constexpr std::size_t kMaxPoseCsvBytes = 16 * kMiB;

//! The largest small generated file read back (metrics.json, a manifest, a tuning CSV) [bytes].
inline constexpr std::size_t kMaxSmallOutputBytes = 16 * kMiB;

//! The largest figure read into a report (a PNG or SVG of 1400x800) [bytes].
inline constexpr std::size_t kMaxFigureBytes = 64 * kMiB;

//! The largest trace CSV read [bytes]: a 1 kHz run of an hour at about 200 bytes a row is 0.7 GB.
inline constexpr std::size_t kMaxTraceBytes = std::size_t{2} << 30;

//! The whole content of the regular file at `path`, read with at most `max_bytes` + 1 bytes whatever
//! the file claims (it may grow while read). `what` names the file in messages ("override file").
//! Throws std::invalid_argument "<path>: <what> ..." when the file cannot be opened (with the
//! system's reason), is not a regular file (a directory, a device such as /dev/zero, a FIFO, a
//! socket; said which), or holds more than `max_bytes` bytes (naming its size and the limit).
//! Follows symbolic links; never blocks on a FIFO.
std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes, std::string_view what);

}  // namespace grindforce::io
