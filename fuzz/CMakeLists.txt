# libFuzzer targets (clang only): the packet decoders (grindforce, ATI RDT, KUKA RSI), with
# AddressSanitizer and UBSan
add_executable(fuzz_protocol fuzz_protocol.cpp ${PROJECT_SOURCE_DIR}/src/runtime/decode_result.cpp
  ${PROJECT_SOURCE_DIR}/src/runtime/protocols/grindforce/codec.cpp
  ${PROJECT_SOURCE_DIR}/src/runtime/protocols/ati_rdt/codec.cpp
  ${PROJECT_SOURCE_DIR}/src/runtime/protocols/kuka_rsi/codec.cpp)
target_include_directories(fuzz_protocol PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_compile_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined)
grindforce_set_warnings(fuzz_protocol)
