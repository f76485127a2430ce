#pragma once
// AES-128 (FIPS-197, encryption only) and AES-128-CMAC (RFC 4493) in portable C++: the SecOC MAC of
// the microcontroller build (issue 17), where OpenSSL does not exist. The host build keeps OpenSSL
// behind aesCmac() (a well-kept library), and tests/test_can_secoc.cpp checks that this one gives
// the RFC's vectors and OpenSSL's MAC on every message it tries. Byte-oriented with the S-box as a
// table: not constant-time with respect to cache timing, which a microcontroller without a data
// cache does not expose; a part with a hardware AES would use it behind aesCmac() instead.
#include <array>
#include <cstddef>
#include <cstdint>

namespace emb::can {

// The expanded key of AES-128: 11 round keys of 16 bytes.
using AesRoundKeys = std::array<std::uint8_t, 176>;

void aes128ExpandKey(const std::uint8_t key[16], AesRoundKeys& rk);
// Encrypts one 16-byte block in place.
void aes128EncryptBlock(const AesRoundKeys& rk, std::uint8_t block[16]);
// RFC 4493 section 2.4: the 16-byte MAC of n bytes of msg (n may be 0).
void aesCmacSoftware(const std::uint8_t key[16], const std::uint8_t* msg, std::size_t n, std::uint8_t mac[16]);

}  // namespace emb::can
