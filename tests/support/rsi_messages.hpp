// KUKA RSI messages the test programs share: the protocol's examples and a long message of the
// kind a KR C4 sends with a full RSI_EthernetConfig (prolog, indentation, many unknown elements).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace grindforce::test {

//! the robot's message of the RSI documentation's example
inline constexpr std::string_view kRsiRobExample =
    R"(<Rob Type="KUKA"><RIst X="445.0" Y="0.0" Z="890.0" A="180.0" B="0.0" C="180.0"/>)"
    R"(<AIPos A1="0.0" A2="-90.0" A3="90.0" A4="0.0" A5="90.0" A6="0.0"/><Delay D="0"/>)"
    R"(<IPOC>123645634563</IPOC></Rob>)";

//! the PC's answer of the same example
inline constexpr std::string_view kRsiSenExample =
    R"(<Sen Type="ImFree"><RKorr X="0.0000" Y="0.0000" Z="0.1234" A="0.0000" B="0.0000" C="0.0000"/>)"
    R"(<IPOC>123645634563</IPOC></Sen>)";

//! a long robot message as a controller sends it: RIst (445.0312, -12.5, 890.125, 179.9981,
//! -0.0021, -179.9995), AIPos (-1.6071, -89.999, 90.0012, 0, 89.9978, -1.6071), Delay 2,
//! IPOC 4208163212, and everything else unknown to the decoder
inline constexpr std::string_view kRsiRobLong = R"(<?xml version="1.0" encoding="UTF-8"?>
<Rob Type="KUKA">
	<RIst X="445.0312" Y="-12.5000" Z="890.1250" A="179.9981" B="-0.0021" C="-179.9995" />
	<RSol X="445.0000" Y="-12.5000" Z="890.0000" A="180.0000" B="0.0000" C="180.0000" />
	<AIPos A1="-1.6071" A2="-89.9990" A3="90.0012" A4="0.0000" A5="89.9978" A6="-1.6071" />
	<ASPos A1="-1.6071" A2="-90.0000" A3="90.0000" A4="0.0000" A5="90.0000" A6="-1.6071" />
	<ELPos E1="0.0000" E2="0.0000" E3="0.0000" E4="0.0000" E5="0.0000" E6="0.0000" />
	<ESPos E1="0.0000" E2="0.0000" E3="0.0000" E4="0.0000" E5="0.0000" E6="0.0000" />
	<MACur A1="0.512" A2="-3.201" A3="2.004" A4="0.011" A5="0.402" A6="0.003" />
	<MECur E1="0.0" E2="0.0" E3="0.0" E4="0.0" E5="0.0" E6="0.0" />
	<Delay D="2" />
	<Tech C11="0.0000" C12="0.0000" C13="0.0000" C14="0.0000" C15="0.0000" C16="0.0000"
	      C17="0.0000" C18="0.0000" C19="0.0000" C110="0.0000" T21="1.5000" T22="0.0000"
	      T23="0.0000" T24="0.0000" T25="0.0000" T26="0.0000" T27="0.0000" T28="0.0000"
	      T29="0.0000" T210="0.0000" />
	<DiL>125</DiL>
	<Digout o1="0" o2="1" o3="0" />
	<Source1>27.6</Source1>
	<FTC Fx="0.125" Fy="-0.250" Fz="5.031" Mx="0.001" My="0.002" Mz="0.000">
		<Filter Type="lowpass" Hz='100'>enabled</Filter>
	</FTC>
	<ProxyType>RSI</ProxyType>
	<ProxyVersion>4.1.3</ProxyVersion>
	<ProxyInfo>KR C4 RSI &amp; Ethernet, config "grinding"</ProxyInfo>
	<!-- the controller's clock, echoed by the answer -->
	<IPOC>4208163212</IPOC>
</Rob>
)";

//! a message's text as the bytes of a datagram
inline std::span<const std::uint8_t> datagram(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace grindforce::test
