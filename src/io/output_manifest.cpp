#include "grindforce/io/output_manifest.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>

#include "grindforce/io/output_batch.hpp"

namespace grindforce::io {
namespace {

namespace fs = std::filesystem;

// a relative path that stays inside its directory, or empty
fs::path safe(const fs::path& relative) {
  const fs::path p = relative.lexically_normal();
  if (p.empty() || p.is_absolute() || p == ".") return {};
  for (const auto& part : p)
    if (part == "..") return {};
  return p;
}

// a file's path relative to `dir`, or empty when it is not inside it
fs::path inside(const fs::path& dir, const fs::path& file) {
  return safe(fs::absolute(file).lexically_normal().lexically_relative(fs::absolute(dir).lexically_normal()));
}

// the largest manifest read [bytes]: a few hundred paths are a few KB
constexpr std::size_t kMaxManifestBytes = std::size_t{16} << 20;

// a file descriptor, closed when it goes
struct Fd {
  int fd{-1};
  explicit Fd(int f) : fd(f) {}
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};

// removes the regular file `relative` under the directory `root` (DIR), descending only through
// real directories (O_NOFOLLOW at every part: never into or through a symbolic link), then the
// directories that removal left empty; anything but a regular file is left alone
void remove_inside(int root, const fs::path& dir, const fs::path& relative) {
  // the chain of directories down to the file's, each opened relative to the one above
  std::vector<std::string> parts;
  for (const auto& part : relative) parts.push_back(part.string());
  if (parts.empty()) return;
  std::vector<int> chain{root};
  std::vector<std::unique_ptr<Fd>> opened;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const int fd = ::openat(chain.back(), parts[i].c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return;  // missing, a symbolic link or not a directory: nothing of ours below
    opened.push_back(std::make_unique<Fd>(fd));
    chain.push_back(fd);
  }
  // the file itself, if it is still a regular file
  struct stat st {};
  if (::fstatat(chain.back(), parts.back().c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode)) return;
  if (::unlinkat(chain.back(), parts.back().c_str(), 0) != 0 && errno != ENOENT)
    throw std::runtime_error((dir / relative).string() +
                             ": cannot remove an earlier run's file: " + std::strerror(errno));
  // the folders it leaves empty, deepest first (a folder that is not empty stays)
  for (std::size_t i = parts.size() - 1; i-- > 0;)
    if (::unlinkat(chain[i], parts[i].c_str(), AT_REMOVEDIR) != 0) break;
}

// the manifest's bytes: empty without one, or when it is not a regular file (never read through a
// symbolic link, nor a device or FIFO); throws when it holds more than kMaxManifestBytes
std::string manifest_text(const fs::path& dir) {
  const fs::path path = dir / kManifestName;
  std::string text;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return text;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    std::array<char, 65536> chunk{};
    for (ssize_t n = 0; text.size() <= kMaxManifestBytes && (n = ::read(fd, chunk.data(), chunk.size())) != 0;) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      text.append(chunk.data(), static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  if (text.size() > kMaxManifestBytes)
    throw std::runtime_error(fmt::format("{}: holds more than {} bytes, more than grindforce ever writes there",
                                         path.string(), kMaxManifestBytes));
  return text;
}

// one relative path a line; those that would leave the directory are skipped
std::vector<fs::path> manifest_paths(const std::string& text) {
  std::vector<fs::path> out;
  for (std::size_t at = 0; at < text.size();) {
    const auto end = std::min(text.find('\n', at), text.size());
    if (const fs::path p = safe(fs::path(text.substr(at, end - at))); !p.empty()) out.push_back(p);
    at = end + 1;
  }
  return out;
}

// the manifest of a set of relative paths, written whole or not at all; left as it is when it
// already says the same (`current`, its bytes as read), which a repeated run's usually does
void write_manifest(const fs::path& dir, const std::set<fs::path>& files, const std::string& current) {
  std::string text;
  for (const auto& f : files) text += f.generic_string() + "\n";
  if (!text.empty() && text == current) return;
  OutputBatch batch;
  batch.add(dir / kManifestName, text);
  batch.commit();
}

}  // namespace

std::vector<fs::path> read_manifest(const fs::path& dir) { return manifest_paths(manifest_text(dir)); }

void replace_outputs(const fs::path& dir, const std::vector<fs::path>& files) {
  // the new set, relative to dir
  std::set<fs::path> keep;
  for (const auto& f : files)
    if (const fs::path p = inside(dir, f); !p.empty()) keep.insert(p);
  // the earlier run's files that this one did not write again, and the folders they leave empty
  const std::string current = manifest_text(dir);
  const Fd root(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (root.fd >= 0)
    for (const auto& old : manifest_paths(current))
      if (!keep.contains(old)) remove_inside(root.fd, dir, old);
  write_manifest(dir, keep, current);
}

void add_outputs(const fs::path& dir, const std::vector<fs::path>& files) {
  const std::string current = manifest_text(dir);
  std::set<fs::path> all;
  for (const auto& f : manifest_paths(current)) all.insert(f);
  for (const auto& f : files)
    if (const fs::path p = inside(dir, f); !p.empty()) all.insert(p);
  write_manifest(dir, all, current);
}

}  // namespace grindforce::io
