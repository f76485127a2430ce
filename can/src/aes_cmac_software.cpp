#include "emb/can/aes_cmac_software.hpp"

#include <cstring>

namespace emb::can {

namespace {

// FIPS-197 Figure 7.
constexpr std::array<std::uint8_t, 256> kSbox = {
    0x63, 0x7c, 0x77, 0x7b, 0xf2, 0x6b, 0x6f, 0xc5, 0x30, 0x01, 0x67, 0x2b, 0xfe, 0xd7, 0xab, 0x76, 0xca, 0x82, 0xc9,
    0x7d, 0xfa, 0x59, 0x47, 0xf0, 0xad, 0xd4, 0xa2, 0xaf, 0x9c, 0xa4, 0x72, 0xc0, 0xb7, 0xfd, 0x93, 0x26, 0x36, 0x3f,
    0xf7, 0xcc, 0x34, 0xa5, 0xe5, 0xf1, 0x71, 0xd8, 0x31, 0x15, 0x04, 0xc7, 0x23, 0xc3, 0x18, 0x96, 0x05, 0x9a, 0x07,
    0x12, 0x80, 0xe2, 0xeb, 0x27, 0xb2, 0x75, 0x09, 0x83, 0x2c, 0x1a, 0x1b, 0x6e, 0x5a, 0xa0, 0x52, 0x3b, 0xd6, 0xb3,
    0x29, 0xe3, 0x2f, 0x84, 0x53, 0xd1, 0x00, 0xed, 0x20, 0xfc, 0xb1, 0x5b, 0x6a, 0xcb, 0xbe, 0x39, 0x4a, 0x4c, 0x58,
    0xcf, 0xd0, 0xef, 0xaa, 0xfb, 0x43, 0x4d, 0x33, 0x85, 0x45, 0xf9, 0x02, 0x7f, 0x50, 0x3c, 0x9f, 0xa8, 0x51, 0xa3,
    0x40, 0x8f, 0x92, 0x9d, 0x38, 0xf5, 0xbc, 0xb6, 0xda, 0x21, 0x10, 0xff, 0xf3, 0xd2, 0xcd, 0x0c, 0x13, 0xec, 0x5f,
    0x97, 0x44, 0x17, 0xc4, 0xa7, 0x7e, 0x3d, 0x64, 0x5d, 0x19, 0x73, 0x60, 0x81, 0x4f, 0xdc, 0x22, 0x2a, 0x90, 0x88,
    0x46, 0xee, 0xb8, 0x14, 0xde, 0x5e, 0x0b, 0xdb, 0xe0, 0x32, 0x3a, 0x0a, 0x49, 0x06, 0x24, 0x5c, 0xc2, 0xd3, 0xac,
    0x62, 0x91, 0x95, 0xe4, 0x79, 0xe7, 0xc8, 0x37, 0x6d, 0x8d, 0xd5, 0x4e, 0xa9, 0x6c, 0x56, 0xf4, 0xea, 0x65, 0x7a,
    0xae, 0x08, 0xba, 0x78, 0x25, 0x2e, 0x1c, 0xa6, 0xb4, 0xc6, 0xe8, 0xdd, 0x74, 0x1f, 0x4b, 0xbd, 0x8b, 0x8a, 0x70,
    0x3e, 0xb5, 0x66, 0x48, 0x03, 0xf6, 0x0e, 0x61, 0x35, 0x57, 0xb9, 0x86, 0xc1, 0x1d, 0x9e, 0xe1, 0xf8, 0x98, 0x11,
    0x69, 0xd9, 0x8e, 0x94, 0x9b, 0x1e, 0x87, 0xe9, 0xce, 0x55, 0x28, 0xdf, 0x8c, 0xa1, 0x89, 0x0d, 0xbf, 0xe6, 0x42,
    0x68, 0x41, 0x99, 0x2d, 0x0f, 0xb0, 0x54, 0xbb, 0x16};

// Multiplication by x in GF(2^8) modulo x^8 + x^4 + x^3 + x + 1 (FIPS-197 section 4.2.1).
std::uint8_t xtime(std::uint8_t a) {
  const unsigned v = a;
  return static_cast<std::uint8_t>((v << 1U) ^ ((v & 0x80U) != 0U ? 0x1BU : 0x00U));
}

void addRoundKey(std::uint8_t s[16], const std::uint8_t* k) {
  for (int i = 0; i < 16; ++i) s[i] ^= k[i];
}

// The state is column-major (s[r + 4c]), as the input bytes fill it (FIPS-197 section 3.4).
void subShift(std::uint8_t s[16]) {
  std::uint8_t t[16];
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) t[r + 4 * c] = kSbox[s[r + 4 * ((c + r) % 4)]];  // ShiftRows: row r left by r
  std::memcpy(s, t, 16);
}

void mixColumns(std::uint8_t s[16]) {
  for (std::size_t c = 0; c < 4; ++c) {
    std::uint8_t* a = s + 4 * c;
    const std::uint8_t a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
    const auto all = static_cast<std::uint8_t>(a0 ^ a1 ^ a2 ^ a3);
    // 2a0 + 3a1 + a2 + a3 = a0 + (a0 + a1)*2 + (a0 + a1 + a2 + a3), and so on.
    a[0] = static_cast<std::uint8_t>(a0 ^ all ^ xtime(static_cast<std::uint8_t>(a0 ^ a1)));
    a[1] = static_cast<std::uint8_t>(a1 ^ all ^ xtime(static_cast<std::uint8_t>(a1 ^ a2)));
    a[2] = static_cast<std::uint8_t>(a2 ^ all ^ xtime(static_cast<std::uint8_t>(a2 ^ a3)));
    a[3] = static_cast<std::uint8_t>(a3 ^ all ^ xtime(static_cast<std::uint8_t>(a3 ^ a0)));
  }
}

// RFC 4493 section 2.3: the subkey one bit left, with Rb = 0x87 folded in when the top bit fell out.
void shiftLeftOne(const std::uint8_t in[16], std::uint8_t out[16]) {
  const bool carry = (in[0] & 0x80U) != 0;
  for (int i = 0; i < 15; ++i) out[i] = static_cast<std::uint8_t>((in[i] << 1U) | (in[i + 1] >> 7U));
  out[15] = static_cast<std::uint8_t>(in[15] << 1U);
  if (carry) out[15] ^= 0x87U;
}

}  // namespace

void aes128ExpandKey(const std::uint8_t key[16], AesRoundKeys& rk) {
  std::memcpy(rk.data(), key, 16);
  std::uint8_t rcon = 0x01;
  for (std::size_t i = 16; i < rk.size(); i += 4) {
    std::uint8_t t[4] = {rk[i - 4], rk[i - 3], rk[i - 2], rk[i - 1]};
    if (i % 16 == 0) {  // RotWord, SubWord, Rcon (FIPS-197 section 5.2)
      const std::uint8_t first = t[0];
      t[0] = static_cast<std::uint8_t>(kSbox[t[1]] ^ rcon);
      t[1] = kSbox[t[2]];
      t[2] = kSbox[t[3]];
      t[3] = kSbox[first];
      rcon = xtime(rcon);
    }
    for (std::size_t j = 0; j < 4; ++j) rk[i + j] = static_cast<std::uint8_t>(rk[i + j - 16] ^ t[j]);
  }
}

void aes128EncryptBlock(const AesRoundKeys& rk, std::uint8_t block[16]) {
  addRoundKey(block, rk.data());
  for (std::size_t round = 1; round < 10; ++round) {
    subShift(block);
    mixColumns(block);
    addRoundKey(block, rk.data() + 16 * round);
  }
  subShift(block);
  addRoundKey(block, rk.data() + 160);
}

void aesCmacSoftware(const std::uint8_t key[16], const std::uint8_t* msg, std::size_t n, std::uint8_t mac[16]) {
  AesRoundKeys rk;
  aes128ExpandKey(key, rk);
  std::uint8_t l[16] = {};
  aes128EncryptBlock(rk, l);
  std::uint8_t k1[16], k2[16];
  shiftLeftOne(l, k1);
  shiftLeftOne(k1, k2);
  const std::size_t blocks = n == 0 ? 1 : (n + 15) / 16;
  const bool complete = n != 0 && n % 16 == 0;
  std::uint8_t x[16] = {};
  for (std::size_t b = 0; b + 1 < blocks; ++b) {
    for (int i = 0; i < 16; ++i) x[i] ^= msg[16 * b + static_cast<std::size_t>(i)];
    aes128EncryptBlock(rk, x);
  }
  // The last block: as it is with K1 when complete, else padded with 10...0 and K2.
  std::uint8_t last[16] = {};
  const std::size_t tail = n - 16 * (blocks - 1);
  if (tail > 0) std::memcpy(last, msg + 16 * (blocks - 1), tail);
  if (!complete) last[tail] = 0x80;
  const std::uint8_t* k = complete ? k1 : k2;
  for (int i = 0; i < 16; ++i) x[i] ^= static_cast<std::uint8_t>(last[i] ^ k[i]);
  aes128EncryptBlock(rk, x);
  std::memcpy(mac, x, 16);
}

}  // namespace emb::can
