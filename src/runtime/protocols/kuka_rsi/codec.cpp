#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>
#include <utility>

namespace grindforce::runtime {
namespace {

using std::string_view;

constexpr std::size_t kMaxDepth = 16;  // elements open at once, the root included
constexpr std::array<string_view, 6> kPoseNames = {"X", "Y", "Z", "A", "B", "C"};
constexpr std::array<string_view, 6> kAxisNames = {"A1", "A2", "A3", "A4", "A5", "A6"};
constexpr std::array<string_view, 1> kDelayNames = {"D"};

// XML whitespace
bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// an ASCII decimal digit
bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

// a character that may start an XML name (any non-ASCII byte is taken as part of one)
bool is_name_start(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':' ||
         static_cast<unsigned char>(c) >= 0x80;
}

// a character that may continue an XML name
bool is_name_char(char c) noexcept { return is_name_start(c) || is_digit(c) || c == '-' || c == '.'; }

// `s` without leading and trailing whitespace
string_view trim(string_view s) noexcept {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// a start tag: its name, the text of its attributes (from after the name to before `>` or `/>`),
// and whether it closes itself
struct StartTag {
  string_view name;
  string_view attributes;
  bool empty{false};
};

// what reading at an attribute's place found
enum class Attribute { read, open_end, empty_end, none, malformed };

// a cursor over the message text; every read checks the end first
class Scanner {
 public:
  explicit Scanner(string_view text) noexcept : text_(text) {}

  // whether everything has been read
  bool at_end() const noexcept { return at_ == text_.size(); }

  // whether the unread text starts with `s`
  bool looking_at(string_view s) const noexcept { return text_.substr(at_).starts_with(s); }

  // whether a start tag begins here
  bool at_element() const noexcept { return looking_at("<") && at_ + 1 < text_.size() && is_name_start(text_[at_ + 1]); }

  // moves past a UTF-8 byte-order mark, if there is one
  void skip_bom() noexcept {
    if (looking_at("\xEF\xBB\xBF")) at_ += 3;
  }

  // moves past whitespace; whether there was any
  bool skip_spaces() noexcept {
    const std::size_t start = at_;
    while (!at_end() && is_space(text_[at_])) ++at_;
    return at_ != start;
  }

  // moves past whitespace, comments and processing instructions; false on an unterminated one
  bool skip_misc() noexcept {
    for (;;) {
      skip_spaces();
      if (looking_at("<!--")) {
        if (!skip_past("-->")) return false;
      } else if (looking_at("<?")) {
        if (!skip_past("?>")) return false;
      } else {
        return true;
      }
    }
  }

  // reads character data up to the next '<' or the end
  string_view text() noexcept {
    const std::size_t start = at_;
    at_ = std::min(text_.find('<', at_), text_.size());
    return text_.substr(start, at_ - start);
  }

  // reads an XML name; empty when none starts here
  string_view name() noexcept {
    const std::size_t start = at_;
    if (!at_end() && is_name_start(text_[at_])) {
      while (!at_end() && is_name_char(text_[at_])) ++at_;
    }
    return text_.substr(start, at_ - start);
  }

  // reads whitespace, then one `name = "value"` (either quote) or the end of a tag
  Attribute attribute(string_view& name_out, string_view& value) noexcept {
    const bool spaced = skip_spaces();
    if (at_end()) return Attribute::none;
    if (looking_at("/>")) {
      at_ += 2;
      return Attribute::empty_end;
    }
    if (looking_at(">")) {
      ++at_;
      return Attribute::open_end;
    }
    name_out = name();
    if (!spaced || name_out.empty()) return Attribute::malformed;
    skip_spaces();
    if (!looking_at("=")) return Attribute::malformed;
    ++at_;
    skip_spaces();
    if (!looking_at("\"") && !looking_at("'")) return Attribute::malformed;
    const char quote = text_[at_++];
    const std::size_t close = text_.find(quote, at_);
    if (close == string_view::npos) return Attribute::malformed;
    value = text_.substr(at_, close - at_);
    at_ = close + 1;
    return value.find('<') == string_view::npos ? Attribute::read : Attribute::malformed;
  }

  // reads a start tag at '<'; false when malformed or truncated (the name is set even then)
  bool start_tag(StartTag& tag) noexcept {
    ++at_;
    tag.name = name();
    const std::size_t begin = at_;
    string_view n;
    string_view v;
    for (;;) {
      const Attribute a = attribute(n, v);
      if (a == Attribute::read) continue;
      if (a != Attribute::open_end && a != Attribute::empty_end) return false;
      tag.empty = a == Attribute::empty_end;
      tag.attributes = text_.substr(begin, at_ - begin - (tag.empty ? 2 : 1));
      return !tag.name.empty();
    }
  }

  // reads an end tag at "</"; false when malformed
  bool end_tag(string_view& name_out) noexcept {
    at_ += 2;
    name_out = name();
    skip_spaces();
    if (name_out.empty() || !looking_at(">")) return false;
    ++at_;
    return true;
  }

 private:
  // moves past the next `terminator`; false when there is none
  bool skip_past(string_view terminator) noexcept {
    const std::size_t found = text_.find(terminator, at_);
    if (found == string_view::npos) return false;
    at_ = found + terminator.size();
    return true;
  }

  string_view text_;
  std::size_t at_{0};
};

// whether an out-of-range decimal is too large rather than too small: its decimal exponent,
// counted from the first nonzero digit, is positive
bool overflows(string_view v) noexcept {
  std::size_t i = v.starts_with('-') ? 1 : 0;
  long long magnitude = 0;
  bool nonzero = false;
  bool fraction = false;
  // the mantissa: digits before the point count up, zeros after it before any nonzero digit down
  for (; i < v.size() && (is_digit(v[i]) || v[i] == '.'); ++i) {
    if (v[i] == '.') {
      fraction = true;
    } else if (!nonzero && v[i] == '0') {
      magnitude -= fraction ? 1 : 0;
    } else {
      nonzero = true;
      magnitude += fraction ? 0 : 1;
    }
  }
  // the exponent, saturated far beyond any double's
  long long exponent = 0;
  bool negative = false;
  if (i < v.size()) ++i;
  if (i < v.size() && (v[i] == '-' || v[i] == '+')) negative = v[i++] == '-';
  for (; i < v.size() && is_digit(v[i]); ++i) exponent = std::min(exponent * 10 + (v[i] - '0'), 1000000000LL);
  return magnitude + (negative ? -exponent : exponent) > 0;
}

// reads a whole attribute value as a double
DecodeResult parse_number(string_view v, double& out) noexcept {
  if (v.empty()) return DecodeResult::bad_field;
  double x = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (end != v.data() + v.size()) return DecodeResult::bad_field;
  if (ec == std::errc::result_out_of_range) {
    if (overflows(v)) return DecodeResult::non_finite;
    x = v.starts_with('-') ? -0.0 : 0.0;
  } else if (ec != std::errc{}) {
    return DecodeResult::bad_field;
  }
  if (!std::isfinite(x)) return DecodeResult::non_finite;
  out = x;
  return DecodeResult::ok;
}

// reads a plain unsigned integer (digits only) that fits T
template <class T>
bool parse_unsigned(string_view v, T& out) noexcept {
  if (v.empty() || !std::all_of(v.begin(), v.end(), is_digit)) return false;
  T x = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc{} || end != v.data() + v.size()) return false;
  out = x;
  return true;
}

// marks a known element as seen; false when it was seen before
bool first_time(bool& seen) noexcept { return !std::exchange(seen, true); }

// reads every one of `names` from a tag's attributes with `parse(index, value)`, each exactly once;
// other attributes are ignored
template <std::size_t N, class Parse>
DecodeResult read_attributes(string_view attributes, const std::array<string_view, N>& names, Parse&& parse) noexcept {
  Scanner s(attributes);
  unsigned seen = 0;
  string_view name;
  string_view value;
  for (Attribute a; (a = s.attribute(name, value)) != Attribute::none;) {
    if (a != Attribute::read) return DecodeResult::bad_field;
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) continue;
    const unsigned bit = 1u << (it - names.begin());
    if ((seen & bit) != 0) return DecodeResult::bad_field;
    seen |= bit;
    if (const DecodeResult r = parse(static_cast<std::size_t>(it - names.begin()), value); r != DecodeResult::ok)
      return r;
  }
  return seen == (1u << N) - 1 ? DecodeResult::ok : DecodeResult::bad_field;
}

// reads the six numbers of RIst, AIPos or RKorr
DecodeResult read_six(const StartTag& tag, const std::array<string_view, 6>& names,
                      std::array<double, 6>& values) noexcept {
  return read_attributes(tag.attributes, names, [&](std::size_t i, string_view v) { return parse_number(v, values[i]); });
}

// reads IPOC's content, a plain unsigned integer, and its end tag
DecodeResult read_ipoc(const StartTag& tag, Scanner& s, std::uint64_t& ipoc) noexcept {
  if (tag.empty) return DecodeResult::bad_field;
  const string_view digits = trim(s.text());
  string_view name;
  if (!s.looking_at("</") || !s.end_tag(name) || name != tag.name) return DecodeResult::bad_field;
  return parse_unsigned(digits, ipoc) ? DecodeResult::ok : DecodeResult::bad_field;
}

// scans a whole message with root element `root`, calling `on_child(tag, scanner, consumed)` for
// every start tag directly below the root; a child that reads its own content sets `consumed`
template <class OnChild>
DecodeResult scan(string_view text, string_view root, OnChild&& on_child) noexcept {
  Scanner s(text);
  // the prolog, then the root's start tag
  s.skip_bom();
  if (!s.skip_misc()) return DecodeResult::bad_field;
  if (!s.at_element()) return DecodeResult::bad_magic;
  StartTag tag;
  const bool well_formed = s.start_tag(tag);
  if (tag.name != root) return DecodeResult::bad_magic;
  if (!well_formed) return DecodeResult::bad_field;
  // the content, down to the root's end tag; the stack holds the names of the open elements
  std::array<string_view, kMaxDepth> open{};
  open[0] = root;
  std::size_t depth = tag.empty ? 0 : 1;
  while (depth > 0) {
    s.text();
    if (s.at_end()) return DecodeResult::bad_field;
    if (s.looking_at("</")) {
      string_view name;
      if (!s.end_tag(name) || name != open[depth - 1]) return DecodeResult::bad_field;
      --depth;
      continue;
    }
    if (s.looking_at("<!--") || s.looking_at("<?")) {
      if (!s.skip_misc()) return DecodeResult::bad_field;
      continue;
    }
    if (!s.at_element() || !s.start_tag(tag)) return DecodeResult::bad_field;
    bool consumed = false;
    if (depth == 1) {
      if (const DecodeResult r = on_child(tag, s, consumed); r != DecodeResult::ok) return r;
    }
    if (consumed || tag.empty) continue;
    if (depth == kMaxDepth) return DecodeResult::bad_field;
    open[depth++] = tag.name;
  }
  // after the root only whitespace, comments and processing instructions
  if (!s.skip_misc() || !s.at_end()) return DecodeResult::bad_field;
  return DecodeResult::ok;
}

// decodes a message with root `root` into `out`: IPOC here, every other child of the root through
// `on_child(tag, message)`; `complete()` tells whether the other required elements were all there
template <class M, class OnChild, class Complete>
DecodeResult decode_message(std::span<const std::uint8_t> bytes, string_view root, M& out, OnChild&& on_child,
                            Complete&& complete) noexcept {
  if (bytes.empty() || bytes.size() > kRsiMaxMessage) return DecodeResult::wrong_size;
  M m;
  bool ipoc = false;
  const string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const DecodeResult r = scan(text, root, [&](const StartTag& t, Scanner& s, bool& consumed) {
    if (t.name != "IPOC") return on_child(t, m);
    consumed = true;
    return first_time(ipoc) ? read_ipoc(t, s, m.ipoc) : DecodeResult::bad_field;
  });
  if (r != DecodeResult::ok) return r;
  if (!ipoc || !complete()) return DecodeResult::bad_field;
  out = m;
  return DecodeResult::ok;
}

// appends to a fixed buffer of at most kRsiMaxMessage bytes, remembering when it ran out of room
class Writer {
 public:
  explicit Writer(std::span<char> out) noexcept : out_(out.first(std::min(out.size(), kRsiMaxMessage))) {}

  // appends text
  void text(string_view s) noexcept {
    if (!ok_ || s.size() > out_.size() - at_) {
      ok_ = false;
      return;
    }
    std::copy(s.begin(), s.end(), out_.begin() + static_cast<std::ptrdiff_t>(at_));
    at_ += s.size();
  }

  // appends a finite number with 4 decimals
  void number(double v) noexcept {
    if (!std::isfinite(v)) ok_ = false;
    if (ok_) put(std::to_chars(out_.data() + at_, out_.data() + out_.size(), v, std::chars_format::fixed, 4));
  }

  // appends an unsigned integer
  void integer(std::uint64_t v) noexcept {
    if (ok_) put(std::to_chars(out_.data() + at_, out_.data() + out_.size(), v));
  }

  // appends ` name="value"` for each of six numbers
  void numbers(const std::array<string_view, 6>& names, const std::array<double, 6>& values) noexcept {
    for (std::size_t i = 0; i < 6; ++i) {
      text(" ");
      text(names[i]);
      text("=\"");
      number(values[i]);
      text("\"");
    }
  }

  // appends `<IPOC>n</IPOC>` and the root's end tag
  void ipoc_and_end(std::uint64_t ipoc, string_view end) noexcept {
    text("<IPOC>");
    integer(ipoc);
    text("</IPOC>");
    text(end);
  }

  // the bytes written, 0 when anything did not fit
  std::size_t size() const noexcept { return ok_ ? at_ : 0; }

 private:
  // takes the result of a std::to_chars into the buffer
  void put(std::to_chars_result r) noexcept {
    if (r.ec != std::errc{}) {
      ok_ = false;
      return;
    }
    at_ = static_cast<std::size_t>(r.ptr - out_.data());
  }

  std::span<char> out_;
  std::size_t at_{0};
  bool ok_{true};
};

}  // namespace

std::size_t encode(const RsiRobotMessage& m, std::span<char> out) noexcept {
  Writer w(out);
  w.text("<Rob Type=\"KUKA\"><RIst");
  w.numbers(kPoseNames, m.rist);
  w.text("/><AIPos");
  w.numbers(kAxisNames, m.aipos);
  w.text("/><Delay D=\"");
  w.integer(m.delay);
  w.text("\"/>");
  w.ipoc_and_end(m.ipoc, "</Rob>");
  return w.size();
}

bool valid_rsi_sen_type(std::string_view type) noexcept {
  if (type.empty() || type.size() > kRsiMaxSenType || !is_name_start(type.front()) ||
      static_cast<unsigned char>(type.front()) >= 0x80 || type.front() == ':')
    return false;
  return std::all_of(type.begin(), type.end(),
                     [](char c) { return static_cast<unsigned char>(c) < 0x80 && c != ':' && is_name_char(c); });
}

std::size_t encode(const RsiSensorMessage& m, std::span<char> out, std::string_view type) noexcept {
  if (!valid_rsi_sen_type(type)) return 0;
  Writer w(out);
  w.text("<Sen Type=\"");
  w.text(type);
  w.text("\"><RKorr");
  w.numbers(kPoseNames, m.rkorr);
  w.text("/>");
  w.ipoc_and_end(m.ipoc, "</Sen>");
  return w.size();
}

DecodeResult decode(std::span<const std::uint8_t> bytes, RsiRobotMessage& out) noexcept {
  bool rist = false, aipos = false, delay = false;
  const auto on_child = [&](const StartTag& t, RsiRobotMessage& m) {
    if (t.name == "RIst") return first_time(rist) ? read_six(t, kPoseNames, m.rist) : DecodeResult::bad_field;
    if (t.name == "AIPos") return first_time(aipos) ? read_six(t, kAxisNames, m.aipos) : DecodeResult::bad_field;
    if (t.name != "Delay") return DecodeResult::ok;
    if (!first_time(delay)) return DecodeResult::bad_field;
    // an empty D (the RSI manual's own example) is no late answer yet
    return read_attributes(t.attributes, kDelayNames, [&](std::size_t, string_view v) {
      if (v.empty()) {
        m.delay = 0;
        return DecodeResult::ok;
      }
      return parse_unsigned(v, m.delay) ? DecodeResult::ok : DecodeResult::bad_field;
    });
  };
  return decode_message(bytes, "Rob", out, on_child, [&] { return rist; });
}

DecodeResult decode(std::span<const std::uint8_t> bytes, RsiSensorMessage& out) noexcept {
  bool rkorr = false, ak = false;
  const auto on_child = [&](const StartTag& t, RsiSensorMessage& m) {
    if (t.name == "AK") return first_time(ak) ? read_six(t, kAxisNames, m.ak) : DecodeResult::bad_field;
    if (t.name != "RKorr") return DecodeResult::ok;
    return first_time(rkorr) ? read_six(t, kPoseNames, m.rkorr) : DecodeResult::bad_field;
  };
  // a Cartesian correction, an axis one, or both
  const DecodeResult r = decode_message(bytes, "Sen", out, on_child, [&] { return rkorr || ak; });
  if (r == DecodeResult::ok) {
    out.has_rkorr = rkorr;
    out.has_ak = ak;
  }
  return r;
}

}  // namespace grindforce::runtime
