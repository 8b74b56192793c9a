#include "grindforce/io/output_batch.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <system_error>

namespace grindforce::io {

OutputBatch::~OutputBatch() {
  std::error_code ec;
  for (const auto& [temp, target] : staged_) std::filesystem::remove(temp, ec);
}

void OutputBatch::add(const std::filesystem::path& path, std::string_view content) {
  // one target, one content
  for (const auto& [temp, target] : staged_)
    if (target == path) throw std::runtime_error(path.string() + ": staged twice in one batch");
  // stage beside the target, so the final rename stays on one file system
  const std::filesystem::path temp = path.string() + fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error(path.string() + ": cannot create the file");
  staged_.emplace_back(temp, path);
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!written || !flushed || !closed) throw std::runtime_error(path.string() + ": write failed");
}

void OutputBatch::commit() {
  // refuse before the first rename what would make a later one fail
  for (const auto& [temp, target] : staged_)
    if (std::filesystem::is_directory(target))
      throw std::runtime_error(target.string() + ": is a directory; nothing was written");
  for (const auto& [temp, target] : staged_) {
    std::error_code ec;
    std::filesystem::rename(temp, target, ec);
    if (ec) throw std::runtime_error(target.string() + ": cannot move into place: " + ec.message());
  }
  staged_.clear();
}

}  // namespace grindforce::io
