#pragma once
//! \file output_batch.hpp
//! \brief Files written whole or not at all: staged beside their targets, then renamed into place.

#include <filesystem>
#include <string_view>
#include <utility>
#include <vector>

namespace grindforce::io {

//! Files written all together or not at all: each is staged beside its target, then all are
//! renamed into place. A failure before commit() leaves no file behind.
class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  //! Removes staged files that were never committed.
  ~OutputBatch();
  //! Stages `content` for `path`; throws std::runtime_error naming the path if it cannot be written
  //! or is already staged in this batch.
  void add(const std::filesystem::path& path, std::string_view content);
  //! Renames every staged file into place; throws std::runtime_error naming the path on failure.
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // temp, target
};

}  // namespace grindforce::io
