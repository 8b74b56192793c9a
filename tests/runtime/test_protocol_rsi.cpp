// the KUKA RSI XML codec: exact layouts, round trips, what real controllers send, every rejection
// next to a case that passes, and random and mutated messages (fixed seed)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grindforce/core/random.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "support/property.hpp"
#include "support/rsi_messages.hpp"

namespace grindforce::runtime {
namespace {

using test::datagram;
using test::kRsiRobExample;
using test::kRsiRobLong;
using test::kRsiSenExample;

// decodes a robot message
DecodeResult rob(std::string_view xml, RsiRobotMessage& out) { return decode(datagram(xml), out); }

// decodes a robot message, for its verdict only
DecodeResult rob(std::string_view xml) {
  RsiRobotMessage m;
  return rob(xml, m);
}

// decodes a sensor message
DecodeResult sen(std::string_view xml, RsiSensorMessage& out) { return decode(datagram(xml), out); }

// decodes a sensor message, for its verdict only
DecodeResult sen(std::string_view xml) {
  RsiSensorMessage m;
  return sen(xml, m);
}

// `text` with its first `from` replaced by `to`; the test fails when there is no `from`
std::string with(std::string_view text, std::string_view from, std::string_view to) {
  std::string s(text);
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// the encoded text of a message, empty when encode refused
template <class M>
std::string text_of(const M& m) {
  std::array<char, kRsiMaxMessage> b{};
  return {b.data(), encode(m, b)};
}

// the documentation's example decodes to its values
TEST(KukaRsi, DecodesTheRobotExample) {
  RsiRobotMessage m;
  ASSERT_EQ(rob(kRsiRobExample, m), DecodeResult::ok);
  EXPECT_EQ(m.rist, (std::array<double, 6>{445.0, 0.0, 890.0, 180.0, 0.0, 180.0}));
  EXPECT_EQ(m.aipos, (std::array<double, 6>{0.0, -90.0, 90.0, 0.0, 90.0, 0.0}));
  EXPECT_EQ(m.delay, 0u);
  EXPECT_EQ(m.ipoc, 123645634563u);
}

// the answer of the example decodes to its values
TEST(KukaRsi, DecodesTheSensorExample) {
  RsiSensorMessage m;
  ASSERT_EQ(decode(datagram(kRsiSenExample), m), DecodeResult::ok);
  EXPECT_EQ(m.rkorr, (std::array<double, 6>{0.0, 0.0, 0.1234, 0.0, 0.0, 0.0}));
  EXPECT_EQ(m.ipoc, 123645634563u);
}

// the answer is written exactly as the documentation's example
TEST(KukaRsi, EncodesTheSensorLayoutExactly) {
  EXPECT_EQ(text_of(RsiSensorMessage{{0.0, 0.0, 0.1234, 0.0, 0.0, 0.0}, 123645634563u}), kRsiSenExample);
  EXPECT_EQ(text_of(RsiSensorMessage{{-1.5, 2.25, -0.00004, 0.00005, 1e6, -359.99996}, 0}),
            R"(<Sen Type="ImFree"><RKorr X="-1.5000" Y="2.2500" Z="-0.0000" A="0.0001" B="1000000.0000" )"
            R"(C="-360.0000"/><IPOC>0</IPOC></Sen>)");
}

// the robot's message is written with RIst, AIPos, Delay and IPOC in that order
TEST(KukaRsi, EncodesTheRobotLayoutExactly) {
  const RsiRobotMessage m{{445.0, 0.0, 890.0, 180.0, 0.0, 180.0},
                          {0.0, -90.0, 90.0, 0.0, 90.0, 0.0},
                          7,
                          std::numeric_limits<std::uint64_t>::max()};
  EXPECT_EQ(text_of(m),
            R"(<Rob Type="KUKA"><RIst X="445.0000" Y="0.0000" Z="890.0000" A="180.0000" B="0.0000" C="180.0000"/>)"
            R"(<AIPos A1="0.0000" A2="-90.0000" A3="90.0000" A4="0.0000" A5="90.0000" A6="0.0000"/>)"
            R"(<Delay D="7"/><IPOC>18446744073709551615</IPOC></Rob>)");
}

// both messages round-trip: to 4 decimals the first time, exactly from then on
TEST(KukaRsi, RoundTrips) {
  const RsiRobotMessage r{{445.03125, -12.5, 890.12346, 179.99999, -0.0021, -179.9995},
                          {-1.6071, -89.999, 90.0012, 0.0, 89.9978, -1.6071},
                          4294967295u,
                          4208163212u};
  RsiRobotMessage r2;
  ASSERT_EQ(rob(text_of(r), r2), DecodeResult::ok);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(r2.rist[i], r.rist[i], 0.51e-4);
    EXPECT_EQ(r2.aipos[i], r.aipos[i]);
  }
  EXPECT_EQ(r2.rist[2], 890.1235);
  EXPECT_EQ(r2.delay, r.delay);
  EXPECT_EQ(r2.ipoc, r.ipoc);
  RsiRobotMessage r3;
  ASSERT_EQ(rob(text_of(r2), r3), DecodeResult::ok);
  EXPECT_EQ(r3.rist, r2.rist);
  const RsiSensorMessage s{{0.1234, -0.5, 3.0, -0.0001, 0.0, 12.3456}, 99};
  RsiSensorMessage s2;
  ASSERT_EQ(decode(datagram(text_of(s)), s2), DecodeResult::ok);
  EXPECT_EQ(s2.rkorr, s.rkorr);
  EXPECT_EQ(s2.ipoc, 99u);
}

// a long message of a real controller's kind, with prolog, tabs, newlines and many unknown
// elements (nested, with text and entities), decodes to its values
TEST(KukaRsi, DecodesALongControllerMessage) {
  EXPECT_GT(kRsiRobLong.size(), 1400u);
  EXPECT_LE(kRsiRobLong.size(), kRsiMaxMessage);
  RsiRobotMessage m;
  ASSERT_EQ(rob(kRsiRobLong, m), DecodeResult::ok);
  EXPECT_EQ(m.rist, (std::array<double, 6>{445.0312, -12.5, 890.125, 179.9981, -0.0021, -179.9995}));
  EXPECT_EQ(m.aipos, (std::array<double, 6>{-1.6071, -89.999, 90.0012, 0.0, 89.9978, -1.6071}));
  EXPECT_EQ(m.delay, 2u);
  EXPECT_EQ(m.ipoc, 4208163212u);
  // with Windows line ends too
  std::string crlf;
  for (char c : kRsiRobLong) crlf.append(c == '\n' ? "\r\n" : std::string(1, c));
  EXPECT_EQ(rob(crlf), DecodeResult::ok);
}

// attribute order, either quote, whitespace around `=` and inside tags, and an explicit end tag
TEST(KukaRsi, AttributeOrderQuotesAndWhitespace) {
  RsiRobotMessage m;
  ASSERT_EQ(rob("\n <Rob\tType = 'KUKA' >\n  <RIst  C=\"6\" B='5'\r\nA = \"4\" Z=\"3\"\tY='2' X=\"1\"  ></RIst >"
                "<IPOC>\n 42 \t</IPOC\n></Rob >\n\n",
                m),
            DecodeResult::ok);
  EXPECT_EQ(m.rist, (std::array<double, 6>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(m.ipoc, 42u);
  // IPOC before RIst, AIPos in any order
  ASSERT_EQ(rob(R"(<Rob><IPOC>7</IPOC><AIPos A6="6" A5="5" A4="4" A3="3" A2="2" A1="1"/>)"
                R"(<RIst X="1" Y="2" Z="3" A="4" B="5" C="6"/></Rob>)",
                m),
            DecodeResult::ok);
  EXPECT_EQ(m.aipos, (std::array<double, 6>{1, 2, 3, 4, 5, 6}));
  // a UTF-8 byte-order mark and a prolog
  EXPECT_EQ(rob(std::string("\xEF\xBB\xBF<?xml version=\"1.0\"?>").append(kRsiRobExample)), DecodeResult::ok);
}

// unknown elements and attributes are skipped, as are comments and processing instructions; a
// known name below an unknown element is not the known element
TEST(KukaRsi, UnknownElementsAndAttributesAreIgnored) {
  RsiRobotMessage m;
  const std::string extra = with(kRsiRobExample, "<Delay",
                                 R"(<Ext a="1"><RIst X="9" Y="9" Z="9" A="9" B="9" C="9"/><IPOC>1</IPOC>)"
                                 R"(text <Deep><Deeper/></Deep></Ext><!-- <IPOC>2</IPOC> --><?pi x?>)"
                                 R"(<ProxyType>RSI</ProxyType><Delay)");
  ASSERT_EQ(rob(extra, m), DecodeResult::ok);
  EXPECT_EQ(m.rist[0], 445.0);
  EXPECT_EQ(m.ipoc, 123645634563u);
  // unknown attributes of known elements, before and after the known ones
  ASSERT_EQ(rob(with(kRsiRobExample, R"(<RIst X="445.0")", R"(<RIst Q="x" X="445.0" T='nan' X1="1")"), m),
            DecodeResult::ok);
  EXPECT_EQ(m.rist[0], 445.0);
  // names are case-sensitive: `rist` is an unknown element, so RIst is missing
  EXPECT_EQ(rob(with(kRsiRobExample, "<RIst", "<rist")), DecodeResult::bad_field);
}

// AIPos and Delay are optional and default to 0
TEST(KukaRsi, OptionalElementsDefaultToZero) {
  RsiRobotMessage m;
  m.delay = 5;
  m.aipos[1] = 3.0;
  ASSERT_EQ(rob(R"(<Rob><RIst X="1" Y="2" Z="3" A="4" B="5" C="6"/><IPOC>1</IPOC></Rob>)", m), DecodeResult::ok);
  EXPECT_EQ(m.aipos, (std::array<double, 6>{}));
  EXPECT_EQ(m.delay, 0u);
}

// empty and longer than kRsiMaxMessage are refused; exactly kRsiMaxMessage passes
TEST(KukaRsi, RejectsBySize) {
  EXPECT_EQ(rob(""), DecodeResult::wrong_size);
  EXPECT_EQ(sen(""), DecodeResult::wrong_size);
  std::string rob_max(kRsiRobExample);
  rob_max.resize(kRsiMaxMessage, ' ');
  std::string sen_max(kRsiSenExample);
  sen_max.resize(kRsiMaxMessage, '\n');
  EXPECT_EQ(rob(rob_max), DecodeResult::ok);
  EXPECT_EQ(sen(sen_max), DecodeResult::ok);
  EXPECT_EQ(rob(rob_max + " "), DecodeResult::wrong_size);
  EXPECT_EQ(sen(sen_max + "\n"), DecodeResult::wrong_size);
}

// a root other than Rob (resp. Sen), or no element at all, is bad_magic
TEST(KukaRsi, RejectsAnotherRoot) {
  EXPECT_EQ(rob(kRsiSenExample), DecodeResult::bad_magic);
  EXPECT_EQ(sen(kRsiRobExample), DecodeResult::bad_magic);
  for (std::string_view root : {"rob", "Robot", "Ro", "ROB", "x:Rob"}) {
    std::string s = with(kRsiRobExample, "<Rob ", std::string("<").append(root).append(" "));
    EXPECT_EQ(rob(with(s, "</Rob>", std::string("</").append(root).append(">"))), DecodeResult::bad_magic) << root;
  }
  EXPECT_EQ(rob("hello"), DecodeResult::bad_magic);
  EXPECT_EQ(rob("< Rob>"), DecodeResult::bad_magic);
  EXPECT_EQ(rob("<?xml version=\"1.0\"?>  "), DecodeResult::bad_magic);
  // but a malformed prolog is a malformed message
  EXPECT_EQ(rob(std::string("<?xml version=\"1.0\"").append(kRsiRobExample)), DecodeResult::bad_field);
  EXPECT_EQ(rob(std::string("<?xml version=\"1.0\"?>").append(kRsiRobExample)), DecodeResult::ok);
}

// IPOC: required, once, a plain unsigned 64-bit integer
TEST(KukaRsi, IpocRules) {
  const auto ipoc = [](std::string_view content) {
    return rob(
        with(kRsiRobExample, "<IPOC>123645634563</IPOC>", std::string("<IPOC>").append(content).append("</IPOC>")));
  };
  for (std::string_view good : {"0", "18446744073709551615", " 42\n", "007"})
    EXPECT_EQ(ipoc(good), DecodeResult::ok) << good;
  for (std::string_view bad :
       {"", " ", "-1", "+1", "1.0", "12a", "1 2", "18446744073709551616", "0x10", "1e3", "<!---->1", "1<X/>"}) {
    EXPECT_EQ(ipoc(bad), DecodeResult::bad_field) << bad;
  }
  RsiRobotMessage m;
  ASSERT_EQ(ipoc("18446744073709551615"), DecodeResult::ok);
  EXPECT_EQ(rob(with(kRsiRobExample, "<IPOC>123645634563</IPOC>", "<IPOC/>")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, "<IPOC>123645634563</IPOC>", "")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, "</IPOC>", "</IPOX>")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, "</IPOC>", "</IPOC><IPOC>1</IPOC>")), DecodeResult::bad_field);
  EXPECT_EQ(sen(with(kRsiSenExample, "<IPOC>123645634563</IPOC>", "")), DecodeResult::bad_field);
  EXPECT_EQ(sen(with(kRsiSenExample, "</IPOC>", "</IPOC><IPOC>1</IPOC>")), DecodeResult::bad_field);
  // an IPOC attribute is ignored like any other
  ASSERT_EQ(rob(with(kRsiRobExample, "<IPOC>", "<IPOC unit=\"ms\">"), m), DecodeResult::ok);
  EXPECT_EQ(m.ipoc, 123645634563u);
}

// RIst with all six attributes is required; AIPos, when present, needs all six too
TEST(KukaRsi, RequiredElementsAndAttributes) {
  EXPECT_EQ(rob(R"(<Rob><IPOC>1</IPOC></Rob>)"), DecodeResult::bad_field);
  EXPECT_EQ(rob(R"(<Rob/>)"), DecodeResult::bad_field);
  for (std::string_view attribute :
       {R"( X="445.0")", R"( Y="0.0")", R"( Z="890.0")", R"( A="180.0")", R"( B="0.0")", R"( C="180.0")"}) {
    EXPECT_EQ(rob(with(kRsiRobExample, attribute, "")), DecodeResult::bad_field) << attribute;
    // the same attribute under another name is not it
    std::string renamed(attribute);
    renamed[1] = 'Q';
    EXPECT_EQ(rob(with(kRsiRobExample, attribute, renamed)), DecodeResult::bad_field) << attribute;
  }
  for (std::string_view attribute : {R"( A1="0.0")", R"( A4="0.0")", R"( A6="0.0")"}) {
    EXPECT_EQ(rob(with(kRsiRobExample, attribute, "")), DecodeResult::bad_field) << attribute;
  }
  EXPECT_EQ(rob(with(kRsiRobExample, R"( A2="-90.0")", R"( A7="-90.0")")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, R"( A2="-90.0")", R"( A7="1" A2="-90.0")")), DecodeResult::ok);
  for (std::string_view attribute : {R"( X="0.0000")", R"( Z="0.1234")", R"( C="0.0000")"}) {
    EXPECT_EQ(sen(with(kRsiSenExample, attribute, "")), DecodeResult::bad_field) << attribute;
  }
  EXPECT_EQ(sen(R"(<Sen Type="ImFree"><IPOC>1</IPOC></Sen>)"), DecodeResult::bad_field);
  EXPECT_EQ(sen(R"(<Sen><RKorr X="0" Y="0" Z="0" A="0" B="0" C="0"/><IPOC>1</IPOC></Sen>)"), DecodeResult::ok);
  // AIPos is for the robot's message only: the answer ignores it, and RKorr in Rob is unknown
  EXPECT_EQ(sen(with(kRsiSenExample, "<IPOC>", R"(<AIPos A1="x"/><IPOC>)")), DecodeResult::ok);
  EXPECT_EQ(rob(with(kRsiRobExample, "<RIst", "<RKorr")), DecodeResult::bad_field);
}

// Delay: optional, but when present its D is empty (0) or a plain unsigned 32-bit integer
TEST(KukaRsi, DelayRules) {
  const auto delay = [](std::string_view tag) { return rob(with(kRsiRobExample, R"(<Delay D="0"/>)", tag)); };
  RsiRobotMessage m;
  ASSERT_EQ(rob(with(kRsiRobExample, R"(D="0")", R"(D="4294967295")"), m), DecodeResult::ok);
  EXPECT_EQ(m.delay, 4294967295u);
  EXPECT_EQ(delay(R"(<Delay D="12" Late="3"/>)"), DecodeResult::ok);
  EXPECT_EQ(delay(""), DecodeResult::ok);
  for (std::string_view bad :
       {R"(<Delay/>)", R"(<Delay d="1"/>)", R"(<Delay D="4294967296"/>)", R"(<Delay D="-1"/>)", R"(<Delay D="1.0"/>)",
        R"(<Delay D=" "/>)", R"(<Delay D=" 1"/>)", R"(<Delay D="1" D="1"/>)"}) {
    EXPECT_EQ(delay(bad), DecodeResult::bad_field) << bad;
  }
}

// the RSI manual's own example carries <Delay D=""/>: an empty D reads as 0 (other drivers' parsers
// do the same), the rest of the message as usual
TEST(KukaRsi, EmptyDelayReadsAsZero) {
  RsiRobotMessage m;
  m.delay = 7;
  ASSERT_EQ(rob(with(kRsiRobExample, R"(<Delay D="0"/>)", R"(<Delay D=""/>)"), m), DecodeResult::ok);
  EXPECT_EQ(m.delay, 0u);
  EXPECT_EQ(m.ipoc, 123645634563u);
  EXPECT_EQ(rob(with(kRsiRobExample, R"(<Delay D="0"/>)", R"(<Delay D=''/>)")), DecodeResult::ok);
}

// the answer's <Sen Type> is the configured SENTYPE; a type that is no XML name is never written
TEST(KukaRsi, SenTypeIsTheGivenOne) {
  RsiSensorMessage s;
  s.ipoc = 12;
  std::array<char, kRsiMaxMessage> text{};
  std::size_t n = encode(s, text, "RSI_Sensor-2");
  ASSERT_GT(n, 0u);
  EXPECT_EQ(std::string_view(text.data(), n).substr(0, 24), R"(<Sen Type="RSI_Sensor-2")");
  n = encode(s, text);
  EXPECT_EQ(std::string_view(text.data(), n).substr(0, 18), R"(<Sen Type="ImFree")");
  for (std::string_view bad :
       {"", "Im Free", "Im\"Free", "1ImFree", "Im<Free", "ns:ImFree", "ImFreeImFreeImFreeImFreeImFreeImF"}) {
    EXPECT_FALSE(valid_rsi_sen_type(bad)) << bad;
    EXPECT_EQ(encode(s, text, bad), 0u) << bad;
  }
  EXPECT_TRUE(valid_rsi_sen_type("ImFreeImFreeImFreeImFreeImFreeIm"));
}

// an answer may carry axis corrections (<AK A1..A6/>) with or without RKorr: decoded and flagged
TEST(KukaRsi, AxisCorrectionsAreDecoded) {
  RsiSensorMessage m;
  ASSERT_EQ(sen(R"(<Sen Type="ImFree"><AK A1="1.5" A2="0" A3="0" A4="0" A5="0" A6="-2"/><IPOC>9</IPOC></Sen>)", m),
            DecodeResult::ok);
  EXPECT_TRUE(m.has_ak);
  EXPECT_FALSE(m.has_rkorr);
  EXPECT_EQ(m.ak[0], 1.5);
  EXPECT_EQ(m.ak[5], -2.0);
  ASSERT_EQ(sen(with(kRsiSenExample, "<IPOC>", R"(<AK A1="0" A2="0" A3="0" A4="0" A5="0" A6="3"/><IPOC>)"), m),
            DecodeResult::ok);
  EXPECT_TRUE(m.has_ak);
  EXPECT_TRUE(m.has_rkorr);
  EXPECT_EQ(sen(R"(<Sen><AK A1="0" A2="0" A3="0" A4="0" A5="0"/><IPOC>9</IPOC></Sen>)"), DecodeResult::bad_field);
  EXPECT_EQ(
      sen(with(
          kRsiSenExample, "<IPOC>",
          R"(<AK A1="0" A2="0" A3="0" A4="0" A5="0" A6="0"/><AK A1="0" A2="0" A3="0" A4="0" A5="0" A6="0"/><IPOC>)")),
      DecodeResult::bad_field);
}

// a known element or attribute given twice is refused
TEST(KukaRsi, RejectsDuplicates) {
  EXPECT_EQ(rob(with(kRsiRobExample, R"(<AIPos)", R"(<RIst X="1" Y="2" Z="3" A="4" B="5" C="6"/><AIPos)")),
            DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, R"(<Delay)", R"(<AIPos A1="0" A2="0" A3="0" A4="0" A5="0" A6="0"/><Delay)")),
            DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, R"(<IPOC)", R"(<Delay D="1"/><IPOC)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, R"( Y="0.0")", R"( Y="0.0" Y="0.0")")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, R"( A3="90.0")", R"( A3="90.0" A3="90.0")")), DecodeResult::bad_field);
  EXPECT_EQ(sen(with(kRsiSenExample, R"(<IPOC)", R"(<RKorr X="0" Y="0" Z="0" A="0" B="0" C="0"/><IPOC)")),
            DecodeResult::bad_field);
  // the same elements, once each, pass
  EXPECT_EQ(rob(with(kRsiRobExample, R"(<AIPos)", R"(<Xyz X="1" Y="2" Z="3" A="4" B="5" C="6"/><AIPos)")),
            DecodeResult::ok);
}

// numbers must parse from end to end with std::from_chars; NaN and infinities are non_finite
TEST(KukaRsi, NumberRules) {
  const auto x = [](std::string_view value, RsiRobotMessage& m) {
    return rob(with(kRsiRobExample, R"(X="445.0")", std::string("X=\"").append(value).append("\"")), m);
  };
  RsiRobotMessage m;
  const std::vector<std::pair<std::string_view, double>> good = {{"1e3", 1000.0},
                                                                 {"-2.5E-1", -0.25},
                                                                 {"0", 0.0},
                                                                 {"-0.0", 0.0},
                                                                 {"123456789.125", 123456789.125},
                                                                 {"1e308", 1e308},
                                                                 {"1e-999", 0.0},
                                                                 {"-1e-999", 0.0},
                                                                 {"0.000000000000000000001", 1e-21}};
  for (const auto& [text, value] : good) {
    ASSERT_EQ(x(text, m), DecodeResult::ok) << text;
    EXPECT_EQ(m.rist[0], value) << text;
  }
  for (std::string_view bad :
       {"", " 1.0", "1.0 ", "+1", "1,5", "1.0x", "0x10", "--1", "1e", "e5", "1.2.3", "one", "1e3e3"}) {
    EXPECT_EQ(x(bad, m), DecodeResult::bad_field) << bad;
  }
  for (std::string_view inf :
       {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e999", "-1e400", "1000e306", "0.01e311"}) {
    EXPECT_EQ(x(inf, m), DecodeResult::non_finite) << inf;
  }
  EXPECT_EQ(sen(with(kRsiSenExample, R"(Z="0.1234")", R"(Z="inf")")), DecodeResult::non_finite);
  EXPECT_EQ(rob(with(kRsiRobExample, R"(A5="90.0")", R"(A5="nan")")), DecodeResult::non_finite);
  EXPECT_EQ(m.rist[0], 1e-21);
}

// unbalanced, mismatched and truncated tags, unterminated quotes and comments, and what may not
// stand in a message, each next to the form that passes
TEST(KukaRsi, RejectsMalformedStructure) {
  const std::string_view m = kRsiRobExample;
  EXPECT_EQ(rob(with(m, "</Rob>", "")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "</Rob>", "</Rbo>")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "</Rob>", "</Rob></Rob>")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "</Rob>", "</Rob><Rob/>")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "</Rob>", "</Rob>x")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "</Rob>", "</Rob> \n<!-- end --><?pi?>\n")), DecodeResult::ok);
  EXPECT_EQ(rob(with(m, "<Delay", "<Tech><Delay")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "<Delay", "<Tech></Tech><Delay")), DecodeResult::ok);
  EXPECT_EQ(rob(with(m, "<Delay", "</Tech><Delay")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, "<Delay", "<Tech></Tech ><Delay")), DecodeResult::ok);
  EXPECT_EQ(rob(with(m, "<Delay", "<Tech></ Tech><Delay")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(X="445.0")", R"(X="445.0)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(X="445.0")", R"(X='445.0")")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(X="445.0")", R"(X=445.0)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(X="445.0")", R"(X)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(X="445.0" Y)", R"(X="445.0"Y)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(<Tech T="<"/><Delay)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(<Tech T=">"/><Delay)")), DecodeResult::ok);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(<!-- unterminated -- ><Delay)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(<![CDATA[x]]><Delay)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(std::string("<!DOCTYPE Rob>").append(m)), DecodeResult::bad_magic);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(< Tech/><Delay)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(<Tech/ ><Delay)")), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(m, R"(<Delay)", R"(<Tech /><Delay)")), DecodeResult::ok);
  // every truncation of a valid message is refused
  for (std::size_t n = 1; n < m.size(); ++n) EXPECT_NE(rob(m.substr(0, n)), DecodeResult::ok) << n;
  for (std::size_t n = 1; n < kRsiSenExample.size(); ++n)
    EXPECT_NE(sen(kRsiSenExample.substr(0, n)), DecodeResult::ok) << n;
  for (std::size_t n = kRsiRobLong.find("<Rob") + 5; n < kRsiRobLong.rfind("</Rob>") + 6; ++n) {
    EXPECT_EQ(rob(kRsiRobLong.substr(0, n)), DecodeResult::bad_field) << n;
  }
}

// 16 elements open at once pass, 17 do not
TEST(KukaRsi, NestingDepth) {
  const auto nested = [](int levels) {
    std::string open, close;
    for (int i = 0; i < levels; ++i) {
      open.append("<E>");
      close.append("</E>");
    }
    return with(kRsiRobExample, "<Delay", open.append(close).append("<Delay"));
  };
  EXPECT_EQ(rob(nested(15)), DecodeResult::ok);
  EXPECT_EQ(rob(nested(16)), DecodeResult::bad_field);
}

// a refused message leaves `out` as it was
TEST(KukaRsi, OutIsWrittenOnlyOnSuccess) {
  RsiRobotMessage m;
  m.ipoc = 77;
  m.rist[0] = 1.0;
  EXPECT_EQ(rob(with(kRsiRobExample, R"(C="180.0")", R"(C="x")"), m), DecodeResult::bad_field);
  EXPECT_EQ(rob(with(kRsiRobExample, R"(C="180.0")", R"(C="nan")"), m), DecodeResult::non_finite);
  EXPECT_EQ(m.ipoc, 77u);
  EXPECT_EQ(m.rist[0], 1.0);
  RsiSensorMessage s;
  s.ipoc = 77;
  EXPECT_EQ(decode(datagram(kRsiRobExample), s), DecodeResult::bad_magic);
  EXPECT_EQ(s.ipoc, 77u);
}

// encode writes nothing it cannot finish: too small a buffer, past kRsiMaxMessage, non-finite values
TEST(KukaRsi, EncodeRefusesWhatDoesNotFit) {
  const RsiSensorMessage s{{0.0, 0.0, 0.1234, 0.0, 0.0, 0.0}, 123645634563u};
  std::array<char, 4 * kRsiMaxMessage> b{};
  const std::size_t n = encode(s, b);
  ASSERT_EQ(n, kRsiSenExample.size());
  for (std::size_t size = 0; size < n; ++size) EXPECT_EQ(encode(s, std::span<char>(b.data(), size)), 0u) << size;
  EXPECT_EQ(encode(s, std::span<char>(b.data(), n)), n);
  const RsiRobotMessage r{{1e300, 0, 0, 0, 0, 0}, {1e300, 1e300, 1e300, 1e300, 1e300, 1e300}, 0, 0};
  EXPECT_EQ(encode(r, b), 0u);
  RsiRobotMessage fits = r;
  fits.aipos = {};
  EXPECT_GT(encode(fits, b), 300u);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    RsiSensorMessage t = s;
    t.rkorr[5] = bad;
    EXPECT_EQ(encode(t, b), 0u);
    RsiRobotMessage u;
    u.aipos[0] = bad;
    EXPECT_EQ(encode(u, b), 0u);
  }
}

// the numbers of a robot message, then its integers
std::pair<std::vector<double>, std::vector<std::uint64_t>> values(const RsiRobotMessage& m) {
  std::vector<double> v(m.rist.begin(), m.rist.end());
  v.insert(v.end(), m.aipos.begin(), m.aipos.end());
  return {v, {m.delay, m.ipoc}};
}

// the numbers of a sensor message, then its integers
std::pair<std::vector<double>, std::vector<std::uint64_t>> values(const RsiSensorMessage& m) {
  return {{m.rkorr.begin(), m.rkorr.end()}, {m.ipoc}};
}

// whether every number of two messages agrees within `tolerance` (relative beyond 1) and every
// integer exactly
template <class M>
bool near(const M& a, const M& b, double tolerance) {
  const auto [x, i] = values(a);
  const auto [y, j] = values(b);
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (std::abs(x[k] - y[k]) > tolerance * std::max(1.0, std::abs(x[k]))) return false;
  }
  return i == j;
}

// a decoded message re-encodes (unless a value needs more than kRsiMaxMessage) and decodes to its
// values within the 4 decimals of the wire; encoding that again gives the same text
template <class M>
void expect_round_trip(const M& decoded) {
  const std::string once = text_of(decoded);
  if (once.empty()) {
    // only a value of 100 digits or more can make a message too long
    const auto numbers = values(decoded).first;
    EXPECT_GE(std::abs(*std::max_element(numbers.begin(), numbers.end(),
                                         [](double a, double b) { return std::abs(a) < std::abs(b); })),
              1e100);
    return;
  }
  M again;
  ASSERT_EQ(decode(datagram(once), again), DecodeResult::ok) << once;
  EXPECT_TRUE(near(decoded, again, 0.51e-4)) << once;
  const std::string twice = text_of(again);
  EXPECT_EQ(twice, once);
  M third;
  ASSERT_EQ(decode(datagram(twice), third), DecodeResult::ok);
  EXPECT_TRUE(near(again, third, 0.0)) << twice;
}

// a random value of any magnitude, sometimes one that is hard to print
double random_value(RandomEngine& rng) {
  switch (rng() % 4) {
    case 0: return static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000) * 1e-4;
    case 1: return std::ldexp(uniform_open01(rng) - 0.5, static_cast<int>(rng() % 200) - 100);
    case 2: return std::ldexp(uniform_open01(rng) - 0.5, static_cast<int>(rng() % 2000) - 1000);
    default: return 0.0;
  }
}

// property: 100,000 random texts and mutations of valid messages never crash a decoder, and every
// accepted message round-trips (fixed seed)
TEST(KukaRsi, RandomAndMutatedMessagesProperty) {
  RandomEngine rng(20261215);
  const auto next = [&](std::uint64_t n) { return static_cast<std::size_t>(rng() % n); };
  constexpr std::string_view alphabet = "<>/=\"' \n\t?!-0123456789.eEnaif+RIstPOCASenKorbD";
  std::size_t robots = 0, sensors = 0, rejected = 0;
  const int cases = grindforce::test::property_cases(100000);
  for (int i = 0; i < cases; ++i) {
    std::string s;
    if (i % 10 == 0) {
      // random text from the XML-ish alphabet
      s.resize(next(200));
      for (auto& c : s) c = alphabet[next(alphabet.size())];
    } else {
      // a valid message, random or one of the fixed ones, then a few edits
      RsiRobotMessage r;
      RsiSensorMessage q;
      for (std::size_t k = 0; k < 6; ++k) {
        r.rist[k] = random_value(rng);
        r.aipos[k] = random_value(rng);
        q.rkorr[k] = random_value(rng);
      }
      r.delay = static_cast<std::uint32_t>(rng());
      r.ipoc = q.ipoc = rng();
      const std::size_t pick = next(5);
      s = pick == 0   ? std::string(kRsiRobLong)
          : pick == 1 ? text_of(r)
          : pick == 2 ? text_of(q)
          : pick == 3 ? std::string(kRsiRobExample)
                      : std::string(kRsiSenExample);
      for (std::size_t e = next(4); e > 0 && !s.empty(); --e) {
        const std::size_t at = next(s.size());
        switch (next(4)) {
          case 0: s[at] = alphabet[next(alphabet.size())]; break;
          case 1: s[at] = static_cast<char>(next(256)); break;
          case 2: s.erase(at, 1 + next(8)); break;
          default: s.insert(at, s.substr(next(s.size()), next(12))); break;
        }
      }
    }
    RsiRobotMessage r;
    RsiSensorMessage q;
    const DecodeResult dr = rob(s, r);
    const DecodeResult dq = decode(datagram(s), q);
    if (dr == DecodeResult::ok) {
      ++robots;
      expect_round_trip(r);
    }
    if (dq == DecodeResult::ok) {
      ++sensors;
      expect_round_trip(q);
    }
    if (dr != DecodeResult::ok && dq != DecodeResult::ok) ++rejected;
  }
  EXPECT_GT(robots, static_cast<std::size_t>(cases / 10));
  EXPECT_GT(sensors, static_cast<std::size_t>(cases / 20));
  EXPECT_GT(rejected, static_cast<std::size_t>(cases / 10));
}

}  // namespace
}  // namespace grindforce::runtime
