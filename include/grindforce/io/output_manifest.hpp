#pragma once
//! \file output_manifest.hpp
//! \brief The list of files grindforce wrote into an output directory, so a later run into the same
//! directory removes the earlier run's files (and never anything else) and leaves exactly its own.
//!
//! The list is `DIR/.grindforce-files`, one path relative to DIR per line. Only entries that stay
//! inside DIR (relative, no `..`) are ever removed, and only regular files: a directory goes only
//! when removing listed files left it empty. The clean-up never descends into or through a symbolic
//! link (each folder is opened with O_NOFOLLOW relative to the one above): a listed path that now
//! passes through a link, or is itself a link, a device or a FIFO, is left alone, and so is whatever
//! the link points to. The manifest itself is read only when it is a regular file (not a link).

#include <filesystem>
#include <string_view>
#include <vector>

namespace grindforce::io {

//! The manifest's file name inside an output directory.
inline constexpr std::string_view kManifestName = ".grindforce-files";

//! The files the manifest of `dir` lists, relative to `dir`; those that would leave `dir` are
//! skipped. Empty without a manifest, or when it is not a regular file; throws std::runtime_error
//! naming it when it holds more than 16 MiB.
std::vector<std::filesystem::path> read_manifest(const std::filesystem::path& dir);

//! After a run wrote `files` (their paths, each inside `dir`, e.g. `dir / "trace.csv"`) into `dir`: removes every file
//! the manifest lists that is not among them, then the directories that removal left empty, and
//! writes the manifest as `files` (whole or not at all; left as it is when it lists exactly them
//! already, as a repeated run's does). Throws std::runtime_error naming a file it cannot remove.
void replace_outputs(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& files);

//! Adds `files` (figures drawn after the data) to the manifest of `dir`.
void add_outputs(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& files);

}  // namespace grindforce::io
