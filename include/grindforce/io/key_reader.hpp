#pragma once
//! \file key_reader.hpp
//! \brief The strict reader of the project's YAML files (scenarios, runtime configs, calibrations, the
//! fault proxy's config): a mapping flattened to dotted keys with their lines, overrides with their
//! origins, typed getters, name tables for choice lists, and the check that every key was asked for.

#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grindforce/core/impedance_params.hpp"

namespace grindforce::io {

//! The names of an enum's values, as files spell them; the first entry is the first name listed.
template <class E, std::size_t N>
using NameTable = std::array<std::pair<std::string_view, E>, N>;

//! The value `table` names `name`, or std::nullopt.
template <class E, std::size_t N>
constexpr std::optional<E> value_named(const NameTable<E, N>& table, std::string_view name) noexcept {
  // the first entry of that name
  for (const auto& [n, e] : table)
    if (n == name) return e;
  return std::nullopt;
}

//! The name `table` gives `value`, or "" when it has none.
template <class E, std::size_t N>
constexpr std::string_view name_of(const NameTable<E, N>& table, E value) noexcept {
  // the first entry of that value
  for (const auto& [n, e] : table)
    if (e == value) return n;
  return {};
}

//! Every name of `table` in order, joined by `separator` ("a | b | c").
template <class E, std::size_t N>
std::string table_names(const NameTable<E, N>& table, std::string_view separator = " | ") {
  // each name, separated
  std::string out;
  for (const auto& entry : table) {
    if (!out.empty()) out += separator;
    out += entry.first;
  }
  return out;
}

//! One override of a key: `--set KEY=VALUE`, or a key of an override file.
struct KeyOverride {
  std::string key;       //!< the dotted key, e.g. "plant.environment.stiffness"
  std::string value;     //!< the value as YAML text
  std::string origin{};  //!< "FILE:LINE" of an override file's key; empty for a `--set`
};

//! One scalar value with where it came from, as a section hands it to another part to read.
struct KeyEntry {
  std::string key;    //!< the dotted key, e.g. "process.spindle_rpm"
  std::string value;  //!< the scalar as YAML text
  //! where it came from: "FILE:LINE: key 'k'", "FILE: --set k" or an override file's "FILE:LINE: key 'k'"
  std::string where;
};

//! How a KeyReader names and bounds its document.
struct KeyReaderOptions {
  //! what the document is, in messages ("the scenario must be a YAML mapping", "no such key in this
  //! scenario")
  std::string_view document{"document"};
  //! the most keys the document may expand to, aliases counted each time they are used
  std::size_t max_keys{10000};
  //! the deepest the mappings may nest
  std::size_t max_depth{16};
  //! whether an empty document reads as an empty mapping (else it is refused as not a mapping)
  bool empty_is_mapping{false};
};

//! Reads typed values out of a YAML mapping flattened to dotted keys ("plant.robot.model"), with the
//! line of each key and the overrides applied over it, and remembers which keys were asked for, so
//! that finish() names every key nobody asked for. Every error is std::invalid_argument and starts
//! with where(key): "FILE:LINE: key 'k'", "FILE: --set k" or "OVERRIDE_FILE:LINE: key 'k'". A value
//! that is null (`key:` or `~`) counts as not given. Not for a control loop: it allocates and throws.
class KeyReader {
 public:
  //! Parses `yaml` (named `source` in errors). Throws on a syntax error ("SOURCE:LINE: YAML syntax
  //! error: ..."), a root that is not a mapping, a key given twice in one mapping ("given twice (first
  //! on line N)"), a key that is not plain text or holds '.', a recursive alias, or more keys or
  //! deeper nesting than `options` allow.
  KeyReader(std::string source, std::string_view yaml, KeyReaderOptions options = {});
  //! A reader of `entries` (a section another reader handed on); each keeps its own where.
  KeyReader(std::string source, std::span<const KeyEntry> entries, KeyReaderOptions options = {});
  //! Frees the reader.
  ~KeyReader();
  //! Takes the reader.
  KeyReader(KeyReader&&) noexcept;
  //! Takes the reader.
  KeyReader& operator=(KeyReader&&) noexcept;
  //! Not copied: a reader's record of what was asked for is its own.
  KeyReader(const KeyReader&) = delete;
  //! Not copied: a reader's record of what was asked for is its own.
  KeyReader& operator=(const KeyReader&) = delete;

  //! Sets `o.key` to `o.value` over the file (a later override of a key wins; a mapping sets each key
  //! below it). Throws on an empty key or part of a key, or a value that is not YAML, naming who gave it.
  void apply(const KeyOverride& o);
  //! Where `key`'s value came from (see the class comment); "SOURCE: key 'k'" when nobody gave it.
  std::string where(const std::string& key) const;
  //! `message` (a range check's, which starts with the key it is about) prefixed by where that key
  //! came from when it was given, else by the source: "SOURCE:LINE: key 'k': k = 3 is out of range".
  std::string located(const std::string& message) const;
  //! Throws std::invalid_argument "where(key): problem".
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  //! The document's name in errors.
  const std::string& source() const noexcept;
  //! Whether the document has no key at all (nor any override).
  bool empty() const noexcept;

  //! Whether `key` has a (non-null) value; marks it asked for.
  bool has(const std::string& key);
  //! Whether the document or an override gives `prefix` or any key below it (marks nothing).
  bool has_section(const std::string& prefix) const;
  //! Marks `prefix` and every key below it asked for, unread (the parts of a file that are allowed
  //! and ignored).
  void ignore(const std::string& prefix);

  //! A required number; missing: "missing (required)" and a near-miss spelling the file has.
  double number(const std::string& key);
  //! A required number; missing: "missing (`reason`)" and a near-miss spelling the file has.
  double required_number(const std::string& key, const std::string& reason);
  //! A number, or `fallback` when not given (no range check).
  double number(const std::string& key, double fallback);
  //! A finite number within [lo, hi], or `fallback` when not given; out of range: "k = v is out of
  //! range: must satisfy lo <= name <= hi `note`".
  double number(const std::string& key, double fallback, double lo, double hi, std::string_view note = {});
  //! A duration [s] within [lo, hi], or `fallback` when not given; as number(), the range in seconds.
  double duration(const std::string& key, double fallback, double lo, double hi);
  //! An integer within [lo, hi], checked before it is narrowed, or `fallback` when not given.
  long long integer(const std::string& key, long long fallback, long long lo, long long hi, std::string_view note = {});
  //! true or false, or `fallback` when not given.
  bool boolean(const std::string& key, bool fallback);
  //! A scalar as text, or `fallback` when not given.
  std::string text(const std::string& key, const std::string& fallback);
  //! A number or a list of numbers; empty when not given.
  std::vector<double> numbers(const std::string& key);
  //! The index of one of `names`, or `fallback` when not given; else "'x' is not one of a | b".
  std::size_t choice_index(const std::string& key, std::span<const std::string_view> names, std::size_t fallback);
  //! One of `table`'s names as its value, or `fallback` when not given; else "'x' is not one of a | b".
  template <class E, std::size_t N>
  E choice(const std::string& key, const NameTable<E, N>& table, E fallback) {
    // the fallback when not given, else by its index in the table's names
    if (!has(key)) return fallback;
    std::array<std::string_view, N> names{};
    for (std::size_t i = 0; i < N; ++i) names[i] = table[i].first;
    return table[choice_index(key, names, 0)].second;
  }

  //! Every value at or below `prefix`, uninterpreted, each with its where, marked asked for, for
  //! another part to read; std::nullopt when neither the file nor an override has one.
  std::optional<std::vector<KeyEntry>> section(const std::string& prefix);
  //! The names directly below `prefix` in the file, in file order ("controllers" -> cic, avic, ...).
  std::vector<std::string> children(const std::string& prefix) const;
  //! "; the file has 'x.kpp' (a misspelling?)": a key under the same parent nobody asked for, close to
  //! `key`'s name; empty when there is none.
  std::string near_miss(const std::string& key) const;
  //! Throws naming every key of the file ("unknown key") and every override ("no such key in this
  //! DOCUMENT") nobody asked for, one per line, each with its where and the asked-for key it is
  //! closest to ("; did you mean 'k'?"); a section given as a value is "expected a mapping", an
  //! override below a value "'k' is a value, not a mapping". An empty or null section is no key.
  void finish() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! Reads a law block at `prefix` ("controllers.dpavic." or "control."): `law` (named by `name` when
//! it is a law's name and `law` is not given), `ntd`, every kImpedanceParameters field the law reads
//! (required ones "missing (required by law L)"; r and h also accepted with the NTD off), and for the
//! adaptive laws `adaptation` and `adapt_from_contact`. `ts` is the law's sample time [s]. Ranges are
//! the params' validate()'s; every key the law does not read is left for finish() to name.
ImpedanceParams read_law_block(KeyReader& in, const std::string& prefix, std::string_view name, double ts);

//! The names of the damping adaptation's forms.
inline constexpr NameTable<DampingAdaptation, 2> kDampingAdaptationNames{{
    {"product", DampingAdaptation::product},
    {"literal_lambda", DampingAdaptation::literal_lambda},
}};

}  // namespace grindforce::io
