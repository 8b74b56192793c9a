#include "grindforce/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "grindforce/core/validation.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::sim {
namespace {

// one leaf of the YAML tree: a scalar, a sequence or a null, with where it came from
struct Leaf {
  YAML::Node node;
  int line{0};  // 1-based line in the file; 0 for an override
  bool from_override{false};
  std::string origin{};  // "FILE:LINE" of an override file's key; empty for a --set
};

// the refusal of a file over kMaxScenarioBytes
std::string too_large(const std::string& source, std::uintmax_t bytes) {
  return source + ": " + std::to_string(bytes) + " bytes is too large for a scenario (the limit is " +
         std::to_string(kMaxScenarioBytes) + " bytes; a scenario is a few KB)";
}

std::string quoted(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

// reads typed values out of a flattened YAML tree and remembers which keys it asked for, so that
// every key nobody asked for can be reported as unknown
class Reader {
 public:
  Reader(std::string source, const YAML::Node& root) : source_(std::move(source)) {
    if (!root.IsMap()) throw std::invalid_argument(source_ + ": the scenario must be a YAML mapping");
    std::vector<YAML::Node> open{root};
    flatten(root, "", open);
  }

  void apply(const Override& o) {
    // an override file's key is named by its file and line, a --set by itself
    const std::string from = o.origin.empty() ? source_ + ": --set " + o.key + "=" + o.value
                                              : o.origin + ": key '" + o.key + "'";
    if (o.key.empty()) throw std::invalid_argument(o.origin.empty() ? source_ + ": --set with an empty key" : from);
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(from + ": " + e.msg);
    }
    overrides_[o.key] = Leaf{value, 0, true, o.origin};
  }

  // "<source>:<line>: key '<key>'", "<file>:<line>: key '<key>'" (an override file) or
  // "<source>: --set <key>": where a key's value came from
  std::string where(const std::string& key) const {
    if (const auto o = overrides_.find(key); o != overrides_.end())
      return o->second.origin.empty() ? source_ + ": --set " + key : o->second.origin + ": key '" + key + "'";
    if (const auto f = file_.find(key); f != file_.end())
      return source_ + ":" + std::to_string(f->second.line) + ": key '" + key + "'";
    return source_ + ": key '" + key + "'";
  }

  // "<file>:<line>: key '<key>'" when an override file gave the key, else std::nullopt
  std::optional<std::string> from_file(const std::string& key) const {
    const auto o = overrides_.find(key);
    if (o == overrides_.end() || o->second.origin.empty()) return std::nullopt;
    return o->second.origin + ": key '" + key + "'";
  }

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw std::invalid_argument(where(key) + ": " + problem);
  }

  // every value at or below `prefix` (file and overrides), uninterpreted, for another part to read;
  // std::nullopt when the file and the overrides have none
  std::optional<std::vector<SectionValue>> section(const std::string& prefix) {
    std::vector<std::string> keys;
    const std::string below = prefix + ".";
    for (const auto& k : order_)
      if (k == prefix || k.rfind(below, 0) == 0) keys.push_back(k);
    for (const auto& [k, leaf] : overrides_)
      if ((k == prefix || k.rfind(below, 0) == 0) && !file_.contains(k)) keys.push_back(k);
    if (keys.empty()) return std::nullopt;
    std::vector<SectionValue> out;
    for (const auto& k : keys) {
      const Leaf& leaf = *find(k);
      if (leaf.node.IsNull()) continue;
      if (!leaf.node.IsScalar()) fail(k, "expected a value, got " + quoted(leaf.node));
      out.push_back(SectionValue{k, leaf.node.Scalar(), where(k)});
    }
    return out;
  }

  const Leaf* find(const std::string& key) {
    asked_.insert(key);
    if (const auto it = overrides_.find(key); it != overrides_.end()) return &it->second;
    if (const auto it = file_.find(key); it != file_.end()) return &it->second;
    return nullptr;
  }

  bool has(const std::string& key) {
    const Leaf* leaf = find(key);
    return leaf != nullptr && !leaf->node.IsNull();
  }

  const Leaf& required(const std::string& key) {
    const Leaf* leaf = find(key);
    if (leaf == nullptr || leaf->node.IsNull()) {
      // a mapping where a value belongs, or a near-miss spelling, says more than "missing"
      const std::string below = key + ".";
      for (const auto& k : order_)
        if (k.rfind(below, 0) == 0) fail(key, "expected a value, got a mapping");
      fail(key, "missing (required)" + near_miss(key));
    }
    return *leaf;
  }

  // "; the file has 'x.kpp'": the closest file key under the same parent that nothing asked for,
  // within one edit of a short name or two of a longer one
  std::string near_miss(const std::string& key) const {
    const std::string parent = key.substr(0, key.rfind('.') + 1);
    const std::string name = key.substr(parent.size());
    std::string best;
    std::size_t best_distance = (name.size() <= 4 ? 1 : 2) + 1;  // the first closest one wins
    for (const auto& k : order_) {
      if (k.rfind(parent, 0) != 0 || k.find('.', parent.size()) != std::string::npos || asked_.contains(k)) continue;
      const std::size_t d = edit_distance(k.substr(parent.size()), name);
      if (d < best_distance) best = k, best_distance = d;
    }
    return best.empty() ? "" : "; the file has '" + best + "' (a misspelling?)";
  }

  static std::size_t edit_distance(const std::string& a, const std::string& b) {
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

  double number_of(const std::string& key, const Leaf& leaf) const {
    if (!leaf.node.IsScalar()) fail(key, "expected a number, got " + quoted(leaf.node));
    try {
      return leaf.node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got " + quoted(leaf.node));
    }
  }

  double number(const std::string& key) { return number_of(key, required(key)); }
  double number(const std::string& key, double fallback) { return has(key) ? number_of(key, *find(key)) : fallback; }

  // an integer within [lo, hi], checked before it is narrowed
  long long integer(const std::string& key, long long fallback, long long lo, long long hi) {
    if (!has(key)) return fallback;
    const Leaf& leaf = *find(key);
    long long value = 0;
    try {
      if (!leaf.node.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      value = leaf.node.as<long long>();
    } catch (const YAML::Exception&) {
      fail(key, "expected an integer, got " + quoted(leaf.node));
    }
    if (value < lo || value > hi) {
      const std::string name = key.substr(key.rfind('.') + 1);
      const std::string rule = hi == std::numeric_limits<long long>::max()
                                   ? "be a non-negative integer"
                                   : "satisfy " + std::to_string(lo) + " <= " + name + " <= " + std::to_string(hi);
      fail(key, key + " = " + std::to_string(value) + " is out of range: must " + rule);
    }
    return value;
  }

  bool boolean(const std::string& key, bool fallback) {
    if (!has(key)) return fallback;
    const Leaf& leaf = *find(key);
    if (leaf.node.IsScalar()) {
      try {
        return leaf.node.as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    fail(key, "expected true or false, got " + quoted(leaf.node));
  }

  std::string text(const std::string& key, const std::string& fallback) {
    if (!has(key)) return fallback;
    const Leaf& leaf = *find(key);
    if (!leaf.node.IsScalar()) fail(key, "expected text, got " + quoted(leaf.node));
    return leaf.node.Scalar();
  }

  // one of a fixed set of names, returned as its index
  std::size_t choice(const std::string& key, const std::vector<std::string>& names, std::size_t fallback) {
    if (!has(key)) return fallback;
    const std::string value = text(key, "");
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == value) return i;
    std::string allowed;
    for (const auto& n : names) allowed += (allowed.empty() ? "" : " | ") + n;
    fail(key, "'" + value + "' is not one of " + allowed);
  }

  // a number or a list of numbers
  std::vector<double> numbers(const std::string& key) {
    std::vector<double> out;
    if (!has(key)) return out;
    const Leaf& leaf = *find(key);
    if (leaf.node.IsScalar()) return {number_of(key, leaf)};
    if (!leaf.node.IsSequence()) fail(key, "expected a number or a list of numbers");
    for (const auto& item : leaf.node)
      out.push_back(number_of(key, Leaf{item, leaf.line, leaf.from_override, leaf.origin}));
    return out;
  }

  // names directly below a prefix in the file, in file order ("controllers" -> cic, avic, ...)
  std::vector<std::string> children(const std::string& prefix) const {
    std::vector<std::string> out;
    const std::string p = prefix + ".";
    for (const auto& key : order_) {
      if (key.rfind(p, 0) != 0) continue;
      const std::string rest = key.substr(p.size());
      const std::string name = rest.substr(0, rest.find('.'));
      if (out.empty() || out.back() != name) out.push_back(name);
    }
    return out;
  }

  // every key of the file and every override must have been asked for
  void finish() const {
    for (const auto& key : order_)
      if (!asked_.contains(key)) fail(key, "unknown key");
    for (const auto& [key, leaf] : overrides_)
      if (!asked_.contains(key)) fail(key, "no such key in this scenario");
  }

  const std::string& source() const { return source_; }

 private:
  [[noreturn]] void fail_at(int line, const std::string& key, const std::string& problem) const {
    throw std::invalid_argument(source_ + ":" + std::to_string(line) + ": key '" + key + "': " + problem);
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
      if (++expanded_ > kMaxScenarioKeys)
        fail_at(line, key,
                "the scenario expands to more than " + std::to_string(kMaxScenarioKeys) +
                    " keys (aliases repeating mappings?); a scenario has about a hundred");
      if (kv.second.IsMap() && kv.second.size() > 0) {
        for (const auto& o : open)
          if (o.is(kv.second)) fail_at(line, key, "an alias to a mapping that contains it (a recursive alias)");
        if (open.size() >= kMaxScenarioDepth)
          fail_at(line, key, "nested deeper than " + std::to_string(kMaxScenarioDepth) + " levels");
        open.push_back(kv.second);
        flatten(kv.second, key, open);
        open.pop_back();
      } else {
        if (file_.contains(key)) fail_at(line, key, "given twice");
        file_[key] = Leaf{kv.second, line, false};
        order_.push_back(key);
      }
    }
  }

  std::size_t expanded_{0};

  std::string source_;
  std::map<std::string, Leaf> file_;
  std::vector<std::string> order_;
  std::map<std::string, Leaf> overrides_;
  std::set<std::string> asked_;
};

// the `identified:` section (identify/cell_output.hpp): tune's default ranges from the intervals
std::optional<IdentifiedRanges> read_identified(Reader& in) {
  if (!in.has("identified.stiffness") && !in.has("identified.delay_samples") && !in.has("identified.source"))
    return std::nullopt;
  IdentifiedRanges r;
  r.source = in.text("identified.source", "");
  // the stiffness interval: two numbers, 0 < lo <= hi
  const auto k = in.numbers("identified.stiffness");
  if (k.size() != 2 || !(k[0] > 0.0) || !(k[0] <= k[1]) || !std::isfinite(k[1]))
    in.fail("identified.stiffness", "expected [LO, HI] in N/m with 0 < LO <= HI (the 95 % interval)");
  r.stiffness_lo = k[0];
  r.stiffness_hi = k[1];
  // the delays: two whole samples, 0 <= lo <= hi <= 64
  const auto d = in.numbers("identified.delay_samples");
  const double max_delay = PositionLoopParams::kMaxDelay;
  if (d.size() != 2 || !(d[0] >= 0.0) || !(d[0] <= d[1]) || !(d[1] <= max_delay) || d[0] != std::floor(d[0]) ||
      d[1] != std::floor(d[1]))
    in.fail("identified.delay_samples", "expected [LO, HI] in whole samples with 0 <= LO <= HI <= 64");
  r.delay_lo = static_cast<int>(d[0]);
  r.delay_hi = static_cast<int>(d[1]);
  return r;
}

ControllerSpec read_controller(Reader& in, const std::string& name, double ts) {
  const std::string p = "controllers." + name + ".";
  ControllerSpec c;
  c.name = name;
  // the law: named by the key itself, or by an explicit `law`
  const std::optional<ImpedanceLaw> named = law_from_name(name);
  const std::string law = in.text(p + "law", named ? std::string(to_string(*named)) : "");
  if (law.empty()) in.fail(p + "law", "missing: '" + name + "' is not a law name, so give law: " + law_names());
  const std::optional<ImpedanceLaw> chosen = law_from_name(law);
  if (!chosen) in.fail(p + "law", "'" + law + "' is not one of " + law_names());
  ImpedanceParams& q = c.params;
  q.law = *chosen;
  q.ts = ts;
  // the tracking differentiator: on by default where the law's table entry says so
  q.use_ntd = in.boolean(p + "ntd", law_traits(q.law).ntd_by_default);
  // every numeric field the law reads, required or with the struct's default; r and h are also
  // accepted (and kept) with the NTD off
  for (const LawParameter& f : kImpedanceParameters) {
    const std::string key = p + std::string(f.key);
    if (law_reads(q.law, f.group, q.use_ntd)) q.*f.field = f.required ? in.number(key) : in.number(key, q.*f.field);
    else if (f.group == LawParameterGroup::ntd)
      q.*f.field = in.number(key, q.*f.field);
  }
  // the adaptation's form, for the adaptive laws
  if (law_reads(q.law, LawParameterGroup::adaptation, q.use_ntd)) {
    q.adaptation = static_cast<DampingAdaptation>(in.choice(p + "adaptation", {"product", "literal_lambda"}, 0));
    q.adapt_from_contact = in.boolean(p + "adapt_from_contact", q.adapt_from_contact);
  }
  // what the paper reports for it
  c.paper.overshoot_pct = in.numbers(p + "paper.overshoot_pct");
  c.paper.error_N = in.numbers(p + "paper.error_N");
  return c;
}

}  // namespace

std::optional<Scenario> spec_default_reading(const Scenario& scenario) {
  Scenario out = scenario;
  bool changed = false;
  for (auto& c : out.controllers) {
    ImpedanceParams& p = c.params;
    const LawTraits& t = law_traits(p.law);
    if (!t.adaptive) continue;
    changed = changed || p.adapt_from_contact || p.use_ntd != t.ntd_by_default;
    p.adapt_from_contact = false;
    p.use_ntd = t.ntd_by_default;
  }
  if (!changed) return std::nullopt;
  return out;
}

std::size_t Scenario::samples() const noexcept { return static_cast<std::size_t>(std::llround(duration / sample_time)); }

std::size_t Scenario::run_memory_bytes() const noexcept {
  // the trace's ten columns and a CSV row each; the arm's samples and their rows too
  std::size_t per_sample = 10 * sizeof(double) + kTraceCsvRowBytes;
  if (plant_traits(plant.model).arm) per_sample += sizeof(ArmSample) + kJointsCsvRowBytes;
  return samples() * per_sample;
}

void require_memory_fits(std::size_t bytes, const std::string& what) {
  if (bytes <= kMaxRunMemoryBytes) return;
  std::ostringstream gib;
  gib.setf(std::ios::fixed);
  gib.precision(1);
  gib << static_cast<double>(bytes) / static_cast<double>(std::size_t{1} << 30);
  throw std::invalid_argument(
      what + " would hold about " + gib.str() + " GiB in memory (the trace and its CSV text), more than the limit of " +
      std::to_string(kMaxRunMemoryBytes >> 30) + " GiB: shorten the duration or lengthen sample_time");
}

const ControllerSpec* Scenario::find_controller(std::string_view wanted) const noexcept {
  for (const auto& c : controllers)
    if (c.name == wanted) return &c;
  return nullptr;
}

void Scenario::validate() const {
  namespace v = grindforce::validation;
  v::require_in("sample_time", sample_time, ranges::kSampleTime);
  v::require_open_interval("duration", duration, 0.0, 1e5 * 3600.0);
  v::require_closed_interval("duration / sample_time", duration / sample_time, 1.0, 1e8);
  require_memory_fits(run_memory_bytes(), "duration / sample_time = " + std::to_string(samples()) + " samples: a run");
  v::require_in("force.desired", force.desired, ranges::kForce);
  if (force.step_time != std::numeric_limits<double>::infinity())
    v::require_greater("force.step_time", force.step_time, 0.0);
  v::require_in("force.step_value", force.step_value, ranges::kForce);
  v::require_in("plant.gap", plant.gap, ranges::kLength);
  plant.robot.validate("plant.robot");
  plant.panda.validate("plant.panda");
  plant.pad.validate("plant.pad");
  plant.environment.validate("plant.environment");
  sensor.validate("sensor");
  sensor.gravity.validate("sensor.gravity");
  if (sensor.model == SensorModelKind::realistic && sensor.cutoff_hz > 0.0)
    v::require_open_interval("sensor.cutoff_hz", sensor.cutoff_hz, 0.0, 0.5 / sample_time);
  // an arc must span the whole path: |s - center| < radius from s = 0 to the path's end
  const SurfaceParams& surf = plant.environment.surface;
  if (surf.profile == SurfaceProfile::arc) {
    const double reach = std::max(std::abs(surf.center), std::abs(surf.feed_speed * duration - surf.center));
    v::require_greater("plant.environment.surface.radius", surf.radius, reach);
  }
  metrics.validate();
  // the steady window must hold samples, or every steady metric is NaN
  if (!std::isnan(metrics.steady_after))
    v::require_closed_interval("metrics.steady_after", metrics.steady_after, 0.0, duration - sample_time);
  if (controllers.empty()) throw std::invalid_argument("controllers: at least one controller is required");
  // names become output folders: plain, portable file names only
  auto check_name = [](const std::string& key, const std::string& value) {
    const bool plain = !value.empty() && std::isalnum(static_cast<unsigned char>(value.front())) && value.size() <= 100 &&
                       std::all_of(value.begin(), value.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
                       });
    if (!plain)
      throw std::invalid_argument(
          key + " = '" + value +
          "' is not a plain name: use at most 100 letters, digits, '.', '_' and '-', starting with a letter or "
          "a digit (it names output folders)");
  };
  check_name("name", name);
  for (const auto& c : controllers) check_name("controllers." + c.name, c.name);
  for (const auto& c : controllers) c.params.validate("controllers." + c.name);
}

void PandaPlantParams::validate(std::string_view prefix) const {
  namespace v = grindforce::validation;
  const std::string p = std::string(prefix) + ".";
  for (double x : path_start) v::require_finite(p + "path_start", x);
  v::require_closed_interval(p + "friction_ratio", friction_ratio, 0.0, 1.0);
  v::require_closed_interval(p + "physics_substeps", physics_substeps, 1.0, 20.0);
  v::require_closed_interval(p + "feed_heading_deg", feed_heading_deg, -180.0, 180.0);
}

Override parse_override(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw std::invalid_argument("--set " + std::string(text) + ": expected KEY=VALUE");
  return Override{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

Scenario parse_scenario(std::string_view yaml, std::string_view source, const std::vector<Override>& overrides) {
  const std::string src(source);
  if (yaml.size() > kMaxScenarioBytes) throw std::invalid_argument(too_large(src, yaml.size()));
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(src + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  Reader in(src, root);
  for (const auto& o : overrides) in.apply(o);

  Scenario s;
  s.source = src;
  // identity and timing
  s.name = in.text("name", std::filesystem::path(src).stem().string());
  s.description = in.text("description", "");
  s.duration = in.number("duration");
  s.sample_time = in.number("sample_time");
  s.seed = static_cast<std::uint64_t>(in.integer("seed", 1, 0, std::numeric_limits<long long>::max()));

  // the desired force
  s.force.desired = in.number("force.desired");
  s.force.step_time = in.number("force.step_time", s.force.step_time);
  s.force.step_value = in.number("force.step_value", s.force.desired);

  // the plant model, by the plant table's names, then the arm's parameters
  std::vector<std::string> plant_names;
  for (const PlantTraits& t : kPlants) plant_names.emplace_back(t.name);
  s.plant.model = kPlants[in.choice("plant.model", plant_names, 0)].kind;
  PandaPlantParams& panda = s.plant.panda;
  if (in.has("plant.panda.path_start")) {
    const auto start = in.numbers("plant.panda.path_start");
    if (start.size() != 3) in.fail("plant.panda.path_start", "expected a list of 3 numbers [x, y, z]");
    std::copy(start.begin(), start.end(), panda.path_start.begin());
  }
  panda.friction_ratio = in.number("plant.panda.friction_ratio", panda.friction_ratio);
  panda.physics_substeps = static_cast<int>(in.integer("plant.panda.physics_substeps", panda.physics_substeps, 1, 20));
  panda.feed_heading_deg = in.number("plant.panda.feed_heading_deg", panda.feed_heading_deg);
  // the tool pad (plant.model: pad)
  PadPlantParams& pad = s.plant.pad;
  pad.stiffness = in.number("plant.pad.stiffness", pad.stiffness);
  pad.damping = in.number("plant.pad.damping", pad.damping);
  pad.mass = in.number("plant.pad.mass", pad.mass);
  pad.substeps = static_cast<int>(in.integer("plant.pad.substeps", pad.substeps, 1, 1000));

  // the robot
  PositionLoopParams& robot = s.plant.robot;
  robot.model = static_cast<PositionLoopKind>(in.choice("plant.robot.model", {"ideal", "second_order"}, 0));
  robot.natural_frequency_hz = in.number("plant.robot.natural_frequency_hz", robot.natural_frequency_hz);
  robot.damping_ratio = in.number("plant.robot.damping_ratio", robot.damping_ratio);
  robot.delay_samples = static_cast<int>(in.integer("plant.robot.delay_samples", 0, 0, PositionLoopParams::kMaxDelay));

  // the environment and its surface
  EnvironmentParams& env = s.plant.environment;
  env.stiffness = in.number("plant.environment.stiffness");
  env.damping = in.number("plant.environment.damping", 0.0);
  SurfaceParams& surf = env.surface;
  surf.profile = static_cast<SurfaceProfile>(
      in.choice("plant.environment.surface.profile", {"flat", "slope", "arc", "sinusoid"}, 0));
  surf.feed_speed = in.number("plant.environment.surface.feed_speed", surf.feed_speed);
  surf.angle_deg = in.number("plant.environment.surface.angle_deg", surf.angle_deg);
  surf.radius = in.number("plant.environment.surface.radius", surf.radius);
  surf.center = in.number("plant.environment.surface.center", surf.center);
  surf.convex = in.boolean("plant.environment.surface.convex", surf.convex);
  surf.amplitude = in.number("plant.environment.surface.amplitude", surf.amplitude);
  surf.wavelength = in.number("plant.environment.surface.wavelength", surf.wavelength);
  StiffnessDisturbance& dist = env.disturbance;
  dist.kind = static_cast<DisturbanceKind>(
      in.choice("plant.environment.disturbance.kind", {"none", "step", "sinusoid"}, 0));
  dist.start = in.number("plant.environment.disturbance.start", dist.start);
  dist.delta = in.number("plant.environment.disturbance.delta", dist.delta);
  dist.amplitude = in.number("plant.environment.disturbance.amplitude", dist.amplitude);
  dist.frequency_hz = in.number("plant.environment.disturbance.frequency_hz", dist.frequency_hz);
  StiffnessPatch& patch = env.patch;
  patch.enabled = in.boolean("plant.environment.patch.enabled", patch.enabled);
  patch.start = in.number("plant.environment.patch.start", patch.start);
  patch.length = in.number("plant.environment.patch.length", patch.length);
  patch.stiffness = in.number("plant.environment.patch.stiffness", patch.stiffness);
  patch.edge = in.number("plant.environment.patch.edge", patch.edge);
  ThinWallParams& wall = env.thin_wall;
  wall.enabled = in.boolean("plant.environment.thin_wall.enabled", wall.enabled);
  wall.stiffness = in.number("plant.environment.thin_wall.stiffness", wall.stiffness);
  wall.frequency_hz = in.number("plant.environment.thin_wall.frequency_hz", wall.frequency_hz);
  wall.damping_ratio = in.number("plant.environment.thin_wall.damping_ratio", wall.damping_ratio);
  s.plant.gap = in.number("plant.gap", 0.0);

  // the sensor
  SensorParams& sensor = s.sensor;
  sensor.model = static_cast<SensorModelKind>(in.choice("sensor.model", {"ideal", "realistic"}, 0));
  sensor.noise_std = in.number("sensor.noise_std", sensor.noise_std);
  sensor.bias = in.number("sensor.bias", sensor.bias);
  sensor.bits = static_cast<int>(in.integer("sensor.bits", sensor.bits, 0, 24));
  sensor.range = in.number("sensor.range", sensor.range);
  sensor.cutoff_hz = in.number("sensor.cutoff_hz", sensor.cutoff_hz);
  sensor.delay_samples = static_cast<int>(in.integer("sensor.delay_samples", 0, 0, SensorParams::kMaxDelay));

  // the tool's weight and the drift as the tool tilts (opt-in)
  SensorGravityParams& gravity = sensor.gravity;
  gravity.enabled = in.boolean("sensor.gravity.enabled", gravity.enabled);
  gravity.compensation = static_cast<GravityCorrection>(
      in.choice("sensor.gravity.compensation", {"none", "tare", "identified"}, 2));
  gravity.calibration_poses = static_cast<int>(in.integer("sensor.gravity.calibration_poses", 10, 3, 1000));
  gravity.calibration_max_tilt_deg = in.number("sensor.gravity.calibration_max_tilt_deg",
                                               gravity.calibration_max_tilt_deg);
  gravity.calibration_force_noise = in.number("sensor.gravity.calibration_force_noise", gravity.calibration_force_noise);
  gravity.calibration_torque_noise = in.number("sensor.gravity.calibration_torque_noise",
                                               gravity.calibration_torque_noise);
  gravity.calibration_seed = static_cast<std::uint64_t>(
      in.integer("sensor.gravity.calibration_seed", 1, 0, std::numeric_limits<long long>::max()));

  // how runs are measured
  s.metrics.band = in.number("metrics.band", s.metrics.band);
  s.metrics.steady_after = in.number("metrics.steady_after", s.metrics.steady_after);

  // the process section, read by the process part (process/process_params.hpp)
  s.process = in.section("process");
  // what identify found, for tune's default ranges
  s.identified = read_identified(in);

  // the controllers, in file order
  for (const auto& name : in.children("controllers")) s.controllers.push_back(read_controller(in, name, s.sample_time));
  if (s.controllers.empty()) in.fail("controllers", "missing (at least one controller is required)");

  // nothing left over, then every range
  in.finish();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    // a range refused names its key first: an override file's key is named by its file and line
    const std::string message = e.what();
    if (const auto at = in.from_file(message.substr(0, message.find(' '))))
      throw std::invalid_argument(*at + ": " + message);
    throw std::invalid_argument(src + ": " + message);
  }
  return s;
}

Scenario load_scenario(std::string_view name_or_path, const std::vector<Override>& overrides) {
  if (const auto text = builtin_scenario_text(name_or_path)) {
    Scenario s = parse_scenario(*text, std::string(name_or_path) + " (built-in)", overrides);
    s.source = "built-in";
    return s;
  }
  const std::string path(name_or_path);
  // neither a built-in name nor a file: say which names there are
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::status(path, ec))) {
    std::string names;
    for (const auto& n : builtin_scenario_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument(path + ": cannot read the file, and it is not a built-in scenario (" + names + ")");
  }
  // a regular file of at most kMaxScenarioBytes, read with at most one byte more
  const std::string text = io::read_text_file(path, kMaxScenarioBytes, "scenario file");
  return parse_scenario(text, path, overrides);
}

}  // namespace grindforce::sim
