#include "grindforce/sim/override_file.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>

#include "grindforce/io/text_file.hpp"

namespace grindforce::sim {
namespace {

// one value rebuilt from the parser's events as flow YAML (what `YAML::Emitter << node` writes for
// the same node: a tag other than the implicit ones kept, keys and values alternating in mappings)
class FlowValue {
 public:
  FlowValue() { out_ << YAML::Flow; }

  // a null (an empty value)
  void null() {
    begin_node();
    out_ << YAML::Null;
  }
  // a scalar, quoted by the emitter where its text needs it
  void scalar(const std::string& tag, const std::string& value) {
    begin_node();
    props(tag);
    out_ << value;
  }
  // a list opens
  void begin_seq(const std::string& tag) {
    begin_node();
    props(tag);
    out_ << YAML::Flow << YAML::BeginSeq;
    states_.push_back(State::entry);
  }
  // a list closes
  void end_seq() {
    out_ << YAML::EndSeq;
    states_.pop_back();
  }
  // a mapping opens
  void begin_map(const std::string& tag) {
    begin_node();
    props(tag);
    out_ << YAML::Flow << YAML::BeginMap;
    states_.push_back(State::key);
  }
  // a mapping closes
  void end_map() {
    out_ << YAML::EndMap;
    states_.pop_back();
  }
  // the value's text
  std::string text() const { return out_.c_str(); }

 private:
  enum class State { entry, key, value };

  // inside a mapping, nodes alternate between key and value
  void begin_node() {
    if (states_.empty()) return;
    State& s = states_.back();
    if (s == State::key) out_ << YAML::Key, s = State::value;
    else if (s == State::value)
      out_ << YAML::Value, s = State::key;
  }
  // an explicit tag (`!!str`), not the implicit '?' of plain or '!' of quoted text
  void props(const std::string& tag) {
    if (!tag.empty() && tag != "?" && tag != "!") out_ << YAML::VerbatimTag(tag);
  }

  YAML::Emitter out_;
  std::vector<State> states_;
};

// the parser's events turned into overrides as they arrive: no tree is built, each event costs
// time linear in its text, and what is kept is bounded by the counts checked on the way
class OverrideEvents final : public YAML::EventHandler {
 public:
  explicit OverrideEvents(const std::string& source) : source_(source) {}

  //! The overrides read, in file order.
  std::vector<Override>& overrides() { return out_; }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override {
    // inside a list value: part of it
    if (list_depth_ > 0) return list_->null();
    // the root: an empty document
    if (frames_.empty()) return;
    // a missing key, or a value left empty
    Frame& f = frames_.back();
    if (!f.has_key) fail(mark.line + 1, f.prefix, "an empty key");
    FlowValue v;
    v.null();
    value_done(v.text());
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    fail(mark.line + 1, current_key(), "an alias (*name): an override file takes plain values only");
  }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, const std::string& value) override {
    // inside a list value: part of it
    if (list_depth_ > 0) return list_->scalar(tag, value);
    if (frames_.empty()) fail(mark.line + 1, "", "an override file must be a YAML mapping of keys to values");
    Frame& f = frames_.back();
    // a key: checked for depth, emptiness and length before it is kept
    if (!f.has_key) {
      if (f.depth > static_cast<int>(kMaxScenarioDepth))
        fail(f.line, f.prefix, "nests deeper than " + std::to_string(kMaxScenarioDepth) + " levels");
      if (value.empty()) fail(mark.line + 1, f.prefix, "an empty key");
      if (f.prefix.size() + 1 + value.size() > kMaxOverrideKeyBytes)
        fail(mark.line + 1, (f.prefix.empty() ? value : f.prefix).substr(0, 40) + "...",
             "a key of more than " + std::to_string(kMaxOverrideKeyBytes) + " characters");
      f.key = f.prefix.empty() ? value : f.prefix + "." + value;
      f.key_line = mark.line + 1;
      f.has_key = f.entries = true;
      return;
    }
    // a value
    FlowValue v;
    v.scalar(tag, value);
    value_done(v.text());
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    // inside a list value: one level deeper
    if (list_depth_ > 0) return ++list_depth_, list_->begin_seq(tag);
    if (frames_.empty()) fail(mark.line + 1, "", "an override file must be a YAML mapping of keys to values");
    const Frame& f = frames_.back();
    if (!f.has_key) fail(mark.line + 1, f.prefix, "a key must be plain text, got a list");
    // a list value: its events are rebuilt as one flow value until it closes
    list_.emplace();
    list_depth_ = 1;
    list_->begin_seq(tag);
  }

  void OnSequenceEnd() override {
    list_->end_seq();
    // the list value closes: it becomes one override
    if (--list_depth_ == 0) value_done(list_->text());
  }

  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, YAML::EmitterStyle::value) override {
    // inside a list value: one level deeper
    if (list_depth_ > 0) return ++list_depth_, list_->begin_map(tag);
    // the root mapping
    if (frames_.empty()) {
      frames_.emplace_back("", 1, 0);
      return;
    }
    // a mapping value: its keys nest below this one (an empty one is the value {})
    const Frame& f = frames_.back();
    if (!f.has_key) fail(mark.line + 1, f.prefix, "a key must be plain text, got a mapping");
    std::string prefix = f.key;
    const int depth = f.depth + 1, line = f.key_line;
    frames_.emplace_back(std::move(prefix), depth, line);
  }

  void OnMapEnd() override {
    // inside a list value: one level up
    if (list_depth_ > 0) return --list_depth_, list_->end_map();
    // a mapping closes: an empty one is the value of its parent's key
    const Frame done = std::move(frames_.back());
    frames_.pop_back();
    if (frames_.empty()) return;
    if (!done.entries) return value_done("{}");
    frames_.back().has_key = false;
  }

 private:
  // one mapping being read: the dotted key it sits under, its depth and that key's line; then the
  // key whose value comes next and its line, and whether it has had a key
  struct Frame {
    Frame(std::string p, int d, int l) : prefix(std::move(p)), depth(d), line(l) {}
    std::string prefix;
    int depth{1};
    int line{0};
    std::string key;
    int key_line{0};
    bool has_key{false};
    bool entries{false};
  };

  // the key whose value is being read, or the mapping's
  std::string current_key() const {
    if (frames_.empty()) return "";
    const Frame& f = frames_.back();
    return f.has_key ? f.key : f.prefix;
  }

  // the current key's value is complete: one override, once per key, at most kMaxScenarioKeys
  void value_done(const std::string& value) {
    Frame& f = frames_.back();
    if (!seen_.insert(f.key).second) fail(f.key_line, f.key, "given twice");
    if (out_.size() >= kMaxScenarioKeys)
      fail(f.key_line, f.key,
           "more than " + std::to_string(kMaxScenarioKeys) + " overrides (a scenario has about a hundred keys)");
    out_.push_back(Override{f.key, value, source_ + ":" + std::to_string(f.key_line)});
    f.has_key = false;
  }

  // "<source>[:<line>][: key '<key>']: <problem>"
  [[noreturn]] void fail(int line, const std::string& key, const std::string& problem) const {
    const std::string where = source_ + (line > 0 ? ":" + std::to_string(line) : std::string());
    throw std::invalid_argument(where + (key.empty() ? "" : ": key '" + key + "'") + ": " + problem);
  }

  const std::string& source_;
  std::vector<Frame> frames_;
  std::optional<FlowValue> list_;  // a list value being rebuilt
  int list_depth_{0};
  std::unordered_set<std::string> seen_;
  std::vector<Override> out_;
};

}  // namespace

std::vector<Override> parse_override_file(std::string_view yaml, std::string_view source) {
  const std::string src(source);
  // bounded before anything is parsed
  if (yaml.size() > io::kMaxOverrideFileBytes) {
    const std::string limit = std::to_string(io::kMaxOverrideFileBytes);
    throw std::invalid_argument(src + ": the override file is " + std::to_string(yaml.size()) +
                                " bytes, more than the limit of " + limit + " bytes");
  }
  // one document, read event by event
  std::istringstream in{std::string(yaml)};
  OverrideEvents events(src);
  try {
    YAML::Parser parser(in);
    parser.HandleNextDocument(events);
    if (parser.HandleNextDocument(events))
      throw std::invalid_argument(src + ": more than one YAML document ('---'); an override file holds one mapping");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(src + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  // an empty or comment-only file says nothing: most likely the wrong file
  if (events.overrides().empty())
    throw std::invalid_argument(src + ": has no overrides (the file is empty or only comments; give KEY: VALUE lines)");
  return std::move(events.overrides());
}

std::vector<Override> read_override_file(std::string_view path) {
  const std::string p(path);
  return parse_override_file(io::read_text_file(p, io::kMaxOverrideFileBytes, "override file"), p);
}

}  // namespace grindforce::sim
