#pragma once
//! \file protocol_settings.hpp
//! \brief A protocol's own config block: the settings type each protocol defines, the set a link's
//! config carries (copied with it), and the config section its row's hook reads the block's keys from.

#include <memory>
#include <string>
#include <vector>

namespace grindforce::io {
class KeyReader;
}  // namespace grindforce::io

namespace grindforce::runtime {

//! The base of a protocol's settings block; a protocol derives its own through SettingsBlock.
struct ProtocolSettings {
  //! Frees the block.
  virtual ~ProtocolSettings() = default;
  //! A copy of the block.
  virtual std::unique_ptr<ProtocolSettings> clone() const = 0;
};

//! A protocol's block `T` (its fields with their defaults), copyable through the base.
template <class T>
struct SettingsBlock : ProtocolSettings {
  //! A copy of the block.
  std::unique_ptr<ProtocolSettings> clone() const override { return std::make_unique<T>(static_cast<const T&>(*this)); }
};

//! The blocks a config carries, at most one per type, copied with the config.
class ProtocolSettingsSet {
 public:
  //! No block: every protocol at its defaults.
  ProtocolSettingsSet() = default;
  //! Copies every block.
  ProtocolSettingsSet(const ProtocolSettingsSet& other) { *this = other; }
  //! Copies every block.
  ProtocolSettingsSet& operator=(const ProtocolSettingsSet& other) {
    // each block cloned, so the copies change apart
    if (this == &other) return *this;
    blocks_.clear();
    for (const auto& b : other.blocks_) blocks_.push_back(b->clone());
    return *this;
  }
  //! Takes the blocks.
  ProtocolSettingsSet(ProtocolSettingsSet&&) noexcept = default;
  //! Takes the blocks.
  ProtocolSettingsSet& operator=(ProtocolSettingsSet&&) noexcept = default;
  //! Frees the blocks.
  ~ProtocolSettingsSet() = default;
  //! The block of type `T`, made with its defaults when absent.
  template <class T>
  T& get() {
    // the block held, or a new one at its defaults
    for (auto& b : blocks_)
      if (auto* t = dynamic_cast<T*>(b.get())) return *t;
    blocks_.push_back(std::make_unique<T>());
    return static_cast<T&>(*blocks_.back());
  }
  //! The block of type `T`, or `T`'s defaults when absent.
  template <class T>
  const T& get() const {
    // the block held, or the defaults
    for (const auto& b : blocks_)
      if (const auto* t = dynamic_cast<const T*>(b.get())) return *t;
    static const T defaults{};
    return defaults;
  }

 private:
  std::vector<std::unique_ptr<ProtocolSettings>> blocks_;
};

//! One map of the config (`robot.*`, `sim_server.*`, ...) as a protocol's hook reads it, through the
//! config's key reader: every key read is known to it, and every error names where the key was given
//! (the file and line, or the override) and the key with the section's prefix.
class ConfigSection {
 public:
  //! The keys of `in` below `prefix` ("robot.").
  ConfigSection(io::KeyReader& in, std::string prefix);
  //! Reads an integer `key` into `out` when given; another value throws naming the key.
  void read(const std::string& key, int& out);
  //! Reads a number `key` into `out` when given; another value throws naming the key.
  void read(const std::string& key, double& out);
  //! Reads a scalar `key` as text into `out` when given; another value throws naming the key.
  void read(const std::string& key, std::string& out);
  //! Reads a number or a list of numbers `key` into `out` when given; another value throws naming the key.
  void read(const std::string& key, std::vector<double>& out);
  //! Reads a finite number within [lo, hi] when given (else throws naming the key, the value and the range).
  void number(const std::string& key, double& out, double lo, double hi);
  //! Throws std::invalid_argument naming where the section's `key` was given.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  io::KeyReader& in_;
  std::string prefix_;
};

}  // namespace grindforce::runtime
