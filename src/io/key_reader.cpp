#include "grindforce/io/key_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "grindforce/core/impedance_law.hpp"
#include "grindforce/core/validation.hpp"

namespace grindforce::io {
namespace {

// one leaf of the YAML tree: a scalar, a sequence, a null or an empty mapping, with where it came from
struct Leaf {
  YAML::Node node;
  int line{0};           // 1-based line in the file; 0 for an override or a handed-on entry
  std::string origin{};  // "FILE:LINE" of an override file's key; empty for a --set
  std::string where{};   // a handed-on entry's own where; empty otherwise
};

// "'text'", "a list", "a mapping" or "nothing": a value as the messages show it
std::string quoted(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

// the number of single-character edits between two names
std::size_t edit_distance(const std::string& a, const std::string& b) {
  // one row of the table at a time
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

// the part of a dotted key up to and including its last dot ("a.b." of "a.b.c"; "" of "a")
std::string parent_of(const std::string& key) { return key.substr(0, key.rfind('.') + 1); }

// the closest of `candidates` under `key`'s parent, within one edit of a short name or two of a
// longer one (the first closest wins); empty when none is
template <class Keys, class Skip>
std::string closest(const std::string& key, const Keys& candidates, Skip skip) {
  const std::string parent = parent_of(key);
  const std::string name = key.substr(parent.size());
  std::string best;
  std::size_t best_distance = (name.size() <= 4 ? 1 : 2) + 1;
  for (const std::string& k : candidates) {
    if (k == key || k.rfind(parent, 0) != 0 || k.find('.', parent.size()) != std::string::npos || skip(k)) continue;
    const std::size_t d = edit_distance(k.substr(parent.size()), name);
    if (d < best_distance) best = k, best_distance = d;
  }
  return best;
}

}  // namespace

struct KeyReader::Impl {
  std::string source;
  KeyReaderOptions options;
  std::map<std::string, Leaf> file;
  std::vector<std::string> order;
  std::map<std::string, Leaf> overrides;
  std::set<std::string> asked;
  std::size_t expanded{0};

  [[noreturn]] void fail_at(int line, const std::string& key, const std::string& problem) const {
    throw std::invalid_argument(source + ":" + std::to_string(line) + ": key '" + key + "': " + problem);
  }

  // the mapping's keys as dotted names, each leaf once; `open` holds the mappings being read, from
  // the root down, so an alias back into one of them is refused rather than followed for ever
  void flatten(const YAML::Node& node, const std::string& prefix, std::vector<YAML::Node>& open) {
    std::map<std::string, int> seen;  // this mapping's keys and their lines
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      // a plain key, once per mapping
      if (!kv.first.IsScalar()) fail_at(line, prefix, "a key must be plain text, got " + quoted(kv.first));
      const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
      if (kv.first.Scalar().find('.') != std::string::npos)
        fail_at(line, key, "a key may not contain '.' (it separates the levels of a key)");
      if (const auto [it, added] = seen.emplace(kv.first.Scalar(), line); !added)
        fail_at(line, key, "given twice (first on line " + std::to_string(it->second) + ")");
      // every key an alias expands to counts: a few nested aliases would otherwise expand to billions
      if (++expanded > options.max_keys)
        fail_at(line, key,
                "the " + std::string(options.document) + " expands to more than " + std::to_string(options.max_keys) +
                    " keys (aliases repeating mappings?)");
      if (kv.second.IsMap() && kv.second.size() > 0) {
        for (const auto& o : open)
          if (o.is(kv.second)) fail_at(line, key, "an alias to a mapping that contains it (a recursive alias)");
        if (open.size() >= options.max_depth)
          fail_at(line, key, "nested deeper than " + std::to_string(options.max_depth) + " levels");
        open.push_back(kv.second);
        flatten(kv.second, key, open);
        open.pop_back();
      } else {
        if (file.contains(key)) fail_at(line, key, "given twice");
        file[key] = Leaf{kv.second, line, {}, {}};
        order.push_back(key);
      }
    }
  }

  // the leaf of `key` (an override before the file), marked asked for; nullptr when none
  const Leaf* find(const std::string& key) {
    asked.insert(key);
    if (const auto it = overrides.find(key); it != overrides.end()) return &it->second;
    if (const auto it = file.find(key); it != file.end()) return &it->second;
    return nullptr;
  }

  // whether something was asked for below `key` (which is then a section, not a value)
  bool asked_below(const std::string& key) const {
    const std::string below = key + ".";
    const auto it = asked.lower_bound(below);
    return it != asked.end() && it->rfind(below, 0) == 0;
  }

  // "; did you mean 'k'?" for the asked-for key closest to `key`, or ""
  std::string did_you_mean(const std::string& key) const {
    const std::string best = closest(key, asked, [this](const std::string& k) {
      return !file.contains(k) && !overrides.contains(k) && asked_below(k);
    });
    return best.empty() ? "" : "; did you mean '" + best + "'?";
  }
};

KeyReader::KeyReader(std::string source, std::string_view yaml, KeyReaderOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source);
  impl_->options = options;
  const std::string& src = impl_->source;
  // the text as YAML: a syntax error names its line
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(src + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(src + ": YAML error: " + e.msg);
  }
  // a mapping (or nothing, where that reads as an empty one), flattened
  if (options.empty_is_mapping && (!root.IsDefined() || root.IsNull())) return;
  if (!root.IsMap())
    throw std::invalid_argument(src + ": the " + std::string(options.document) + " must be a YAML mapping");
  std::vector<YAML::Node> open{root};
  impl_->flatten(root, "", open);
}

KeyReader::KeyReader(std::string source, std::span<const KeyEntry> entries, KeyReaderOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source);
  impl_->options = options;
  // each entry a scalar leaf with its own where
  for (const KeyEntry& e : entries) {
    if (impl_->file.contains(e.key)) throw std::invalid_argument(e.where + ": given twice");
    impl_->file[e.key] = Leaf{YAML::Node(e.value), 0, {}, e.where};
    impl_->order.push_back(e.key);
  }
}

KeyReader::~KeyReader() = default;
KeyReader::KeyReader(KeyReader&&) noexcept = default;
KeyReader& KeyReader::operator=(KeyReader&&) noexcept = default;

void KeyReader::apply(const KeyOverride& o) {
  // an override file's key is named by its file and line, a --set by itself
  const std::string& src = impl_->source;
  const std::string from = o.origin.empty() ? src + ": --set " + o.key + "=" + o.value
                                            : o.origin + ": key '" + o.key + "'";
  if (o.key.empty()) throw std::invalid_argument(o.origin.empty() ? src + ": --set with an empty key" : from);
  if (o.key.front() == '.' || o.key.back() == '.' || o.key.find("..") != std::string::npos)
    throw std::invalid_argument(from + ": a part of the key is empty");
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(from + ": the value is not YAML: " + e.msg);
  }
  // a mapping sets each key below it, as the file would
  if (value.IsMap() && value.size() > 0) {
    for (const auto& kv : value) {
      if (!kv.first.IsScalar()) throw std::invalid_argument(from + ": a key must be plain text");
      YAML::Emitter out;
      out << kv.second;
      apply(KeyOverride{o.key + "." + kv.first.Scalar(), out.c_str(), o.origin});
    }
    return;
  }
  impl_->overrides[o.key] = Leaf{value, 0, o.origin, {}};
}

std::string KeyReader::where(const std::string& key) const {
  // an override first, then the file, then nobody
  const std::string& src = impl_->source;
  if (const auto o = impl_->overrides.find(key); o != impl_->overrides.end())
    return o->second.origin.empty() ? src + ": --set " + key : o->second.origin + ": key '" + key + "'";
  if (const auto f = impl_->file.find(key); f != impl_->file.end()) {
    if (!f->second.where.empty()) return f->second.where;
    return src + ":" + std::to_string(f->second.line) + ": key '" + key + "'";
  }
  return src + ": key '" + key + "'";
}

std::string KeyReader::located(const std::string& message) const {
  // the key the message starts with, where it was given
  const std::string key = message.substr(0, message.find_first_of(" :"));
  if (impl_->overrides.contains(key) || impl_->file.contains(key)) return where(key) + ": " + message;
  return impl_->source + ": " + message;
}

void KeyReader::fail(const std::string& key, const std::string& problem) const {
  throw std::invalid_argument(where(key) + ": " + problem);
}

const std::string& KeyReader::source() const noexcept { return impl_->source; }

bool KeyReader::empty() const noexcept { return impl_->file.empty() && impl_->overrides.empty(); }

bool KeyReader::has(const std::string& key) {
  const Leaf* leaf = impl_->find(key);
  return leaf != nullptr && !leaf->node.IsNull();
}

bool KeyReader::has_section(const std::string& prefix) const {
  // the key itself, or any key below it, in the file or an override
  const std::string below = prefix + ".";
  auto given = [&](const std::map<std::string, Leaf>& keys) {
    if (keys.contains(prefix)) return true;
    const auto it = keys.lower_bound(below);
    return it != keys.end() && it->first.rfind(below, 0) == 0;
  };
  return given(impl_->file) || given(impl_->overrides);
}

void KeyReader::ignore(const std::string& prefix) {
  // every key at or below the prefix
  const std::string below = prefix + ".";
  for (const auto& k : impl_->order)
    if (k == prefix || k.rfind(below, 0) == 0) impl_->asked.insert(k);
  for (const auto& [k, leaf] : impl_->overrides)
    if (k == prefix || k.rfind(below, 0) == 0) impl_->asked.insert(k);
}

std::string KeyReader::near_miss(const std::string& key) const {
  const auto asked = [this](const std::string& k) { return impl_->asked.contains(k); };
  const std::string best = closest(key, impl_->order, asked);
  return best.empty() ? "" : "; the file has '" + best + "' (a misspelling?)";
}

double KeyReader::number(const std::string& key) { return required_number(key, "required"); }

double KeyReader::required_number(const std::string& key, const std::string& reason) {
  const Leaf* leaf = impl_->find(key);
  if (leaf == nullptr || leaf->node.IsNull()) {
    // a mapping where a value belongs, or a near-miss spelling, says more than "missing"
    const std::string below = key + ".";
    for (const auto& k : impl_->order)
      if (k.rfind(below, 0) == 0) fail(key, "expected a value, got a mapping");
    fail(key, "missing (" + reason + ")" + near_miss(key));
  }
  if (!leaf->node.IsScalar()) fail(key, "expected a number, got " + quoted(leaf->node));
  try {
    return leaf->node.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number, got " + quoted(leaf->node));
  }
}

double KeyReader::number(const std::string& key, double fallback) {
  return has(key) ? required_number(key, "required") : fallback;
}

double KeyReader::number(const std::string& key, double fallback, double lo, double hi, std::string_view note) {
  const double value = number(key, fallback);
  // the range, worded as validate() words it
  try {
    if (hi == std::numeric_limits<double>::infinity()) validation::require_at_least(key, value, lo);
    else
      validation::require_closed_interval(key, value, lo, hi);
  } catch (const std::invalid_argument& e) {
    fail(key, std::string(e.what()) + (note.empty() ? "" : " " + std::string(note)));
  }
  return value;
}

double KeyReader::duration(const std::string& key, double fallback, double lo, double hi) {
  return number(key, fallback, lo, hi, "[s]");
}

long long KeyReader::integer(const std::string& key, long long fallback, long long lo, long long hi,
                             std::string_view note) {
  if (!has(key)) return fallback;
  const Leaf& leaf = *impl_->find(key);
  // a whole number, then its range
  long long value = 0;
  try {
    if (!leaf.node.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    value = leaf.node.as<long long>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got " + quoted(leaf.node));
  }
  if (value < lo || value > hi) {
    const std::string name = key.substr(key.rfind('.') + 1);
    const std::string rule = lo == 0 && hi == std::numeric_limits<long long>::max()
                                 ? "be a non-negative integer"
                                 : "satisfy " + std::to_string(lo) + " <= " + name + " <= " + std::to_string(hi);
    fail(key, key + " = " + std::to_string(value) + " is out of range: must " + rule +
                  (note.empty() ? "" : " " + std::string(note)));
  }
  return value;
}

bool KeyReader::boolean(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  const Leaf& leaf = *impl_->find(key);
  if (leaf.node.IsScalar()) {
    try {
      return leaf.node.as<bool>();
    } catch (const YAML::Exception&) {
    }
  }
  fail(key, "expected true or false, got " + quoted(leaf.node));
}

std::string KeyReader::text(const std::string& key, const std::string& fallback) {
  if (!has(key)) return fallback;
  const Leaf& leaf = *impl_->find(key);
  if (!leaf.node.IsScalar()) fail(key, "expected text, got " + quoted(leaf.node));
  return leaf.node.Scalar();
}

std::vector<double> KeyReader::numbers(const std::string& key) {
  std::vector<double> out;
  if (!has(key)) return out;
  const Leaf& leaf = *impl_->find(key);
  if (leaf.node.IsScalar()) return {number(key, 0.0)};
  if (!leaf.node.IsSequence()) fail(key, "expected a number or a list of numbers");
  // each item a number
  for (const auto& item : leaf.node) {
    if (!item.IsScalar()) fail(key, "expected a number, got " + quoted(item));
    try {
      out.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got " + quoted(item));
    }
  }
  return out;
}

std::size_t KeyReader::choice_index(const std::string& key, std::span<const std::string_view> names,
                                    std::size_t fallback) {
  if (!has(key)) return fallback;
  const std::string value = text(key, "");
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == value) return i;
  // the names allowed, in order
  std::string allowed;
  for (const auto& n : names) allowed += (allowed.empty() ? "" : " | ") + std::string(n);
  fail(key, "'" + value + "' is not one of " + allowed);
}

std::optional<std::vector<KeyEntry>> KeyReader::section(const std::string& prefix) {
  // the file's keys in file order, then the overrides the file does not have
  std::vector<std::string> keys;
  const std::string below = prefix + ".";
  for (const auto& k : impl_->order)
    if (k == prefix || k.rfind(below, 0) == 0) keys.push_back(k);
  for (const auto& [k, leaf] : impl_->overrides)
    if ((k == prefix || k.rfind(below, 0) == 0) && !impl_->file.contains(k)) keys.push_back(k);
  if (keys.empty()) return std::nullopt;
  // each a scalar; a null is left out
  std::vector<KeyEntry> out;
  for (const auto& k : keys) {
    const Leaf& leaf = *impl_->find(k);
    if (leaf.node.IsNull()) continue;
    if (!leaf.node.IsScalar()) fail(k, "expected a value, got " + quoted(leaf.node));
    out.push_back(KeyEntry{k, leaf.node.Scalar(), where(k)});
  }
  return out;
}

std::vector<std::string> KeyReader::children(const std::string& prefix) const {
  std::vector<std::string> out;
  const std::string p = prefix + ".";
  for (const auto& key : impl_->order) {
    if (key.rfind(p, 0) != 0) continue;
    const std::string rest = key.substr(p.size());
    const std::string name = rest.substr(0, rest.find('.'));
    if (out.empty() || out.back() != name) out.push_back(name);
  }
  return out;
}

void KeyReader::finish() const {
  const Impl& d = *impl_;
  std::string problems;
  auto add = [&](const std::string& line) { problems += (problems.empty() ? "" : "\n") + line; };
  // the file's keys nobody asked for; a section given as a value is named as such
  for (const auto& key : d.order) {
    if (d.asked.contains(key)) continue;
    if (d.asked_below(key)) {
      const YAML::Node& node = d.file.at(key).node;
      if (node.IsNull() || (node.IsMap() && node.size() == 0)) continue;
      add(where(key) + ": expected a mapping, got " + quoted(node));
      continue;
    }
    add(where(key) + ": unknown key" + d.did_you_mean(key));
  }
  // the overrides nobody asked for; one below a value is named as such
  for (const auto& [key, leaf] : d.overrides) {
    if (d.asked.contains(key)) continue;
    if (d.asked_below(key) && (leaf.node.IsNull() || (leaf.node.IsMap() && leaf.node.size() == 0))) continue;
    std::string value_above;
    for (auto dot = key.rfind('.'); dot != std::string::npos && dot > 0; dot = key.rfind('.', dot - 1)) {
      const std::string above = key.substr(0, dot);
      const Leaf* l = nullptr;
      if (const auto o = d.overrides.find(above); o != d.overrides.end()) l = &o->second;
      else if (const auto f = d.file.find(above); f != d.file.end())
        l = &f->second;
      if (l != nullptr && !l->node.IsNull() && !(l->node.IsMap() && l->node.size() == 0)) value_above = above;
    }
    if (!value_above.empty()) add(where(key) + ": '" + value_above + "' is a value, not a mapping");
    else
      add(where(key) + ": no such key in this " + std::string(d.options.document) + d.did_you_mean(key));
  }
  if (!problems.empty()) throw std::invalid_argument(problems);
}

ImpedanceParams read_law_block(KeyReader& in, const std::string& prefix, std::string_view name, double ts) {
  ImpedanceParams q;
  // the law: named by the block itself, or by an explicit `law`
  const std::optional<ImpedanceLaw> named = law_from_name(name);
  const std::string law = in.text(prefix + "law", named ? std::string(to_string(*named)) : "");
  const std::string laws = law_names();
  if (law.empty() && name.empty()) in.fail(prefix + "law", "missing (required: one of " + laws + ")");
  if (law.empty())
    in.fail(prefix + "law", "missing: '" + std::string(name) + "' is not a law name, so give law: " + laws);
  const std::optional<ImpedanceLaw> chosen = law_from_name(law);
  if (!chosen) in.fail(prefix + "law", "'" + law + "' is not one of " + laws);
  q.law = *chosen;
  q.ts = ts;
  // the tracking differentiator: on by default where the law's table entry says so
  q.use_ntd = in.boolean(prefix + "ntd", law_traits(q.law).ntd_by_default);
  // every numeric field the law reads, required or with the struct's default; r and h are also
  // accepted (and kept) with the NTD off
  for (const LawParameter& f : kImpedanceParameters) {
    const std::string key = prefix + std::string(f.key);
    if (law_reads(q.law, f.group, q.use_ntd))
      q.*f.field = f.required ? in.required_number(key, "required by law " + law) : in.number(key, q.*f.field);
    else if (f.group == LawParameterGroup::ntd)
      q.*f.field = in.number(key, q.*f.field);
  }
  // the adaptation's form, for the adaptive laws
  if (law_reads(q.law, LawParameterGroup::adaptation, q.use_ntd)) {
    q.adaptation = in.choice(prefix + "adaptation", kDampingAdaptationNames, DampingAdaptation::product);
    q.adapt_from_contact = in.boolean(prefix + "adapt_from_contact", q.adapt_from_contact);
  }
  return q;
}

}  // namespace grindforce::io
