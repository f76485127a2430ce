// aesCmac() of the host build: OpenSSL's CMAC (Debian libssl-dev). The microcontroller build has
// no OpenSSL and uses aes_cmac_target.cpp (the software AES of aes_cmac_software.hpp) instead.
#include <openssl/core_names.h>
#include <openssl/evp.h>
#include <openssl/params.h>

#include "emb/can/secoc.hpp"

namespace emb::can {

bool aesCmac(const SecOcKey& key, const std::uint8_t* msg, std::size_t n, std::uint8_t mac[16]) {
  // The MAC and a context keyed once are kept per thread: fetching the algorithm and setting the key
  // for every frame cost a 1 ms loop an overrun under a bus flood in the VM (one CMAC per random
  // frame that passes the CRC and content checks). Re-initialising with a null key reuses the key.
  struct Cached {
    EVP_MAC* mac = nullptr;
    EVP_MAC_CTX* ctx = nullptr;
    SecOcKey key{};
    bool keyed = false;
    ~Cached() {
      EVP_MAC_CTX_free(ctx);
      EVP_MAC_free(mac);
    }
  };
  thread_local Cached c;
  if (c.mac == nullptr) c.mac = EVP_MAC_fetch(nullptr, "CMAC", nullptr);
  if (c.mac == nullptr) return false;
  if (c.ctx == nullptr) c.ctx = EVP_MAC_CTX_new(c.mac);
  if (c.ctx == nullptr) return false;
  bool ok = false;
  if (!c.keyed || c.key != key) {
    char cipher[] = "AES-128-CBC";
    const OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_CIPHER, cipher, 0), OSSL_PARAM_END};
    ok = EVP_MAC_init(c.ctx, key.data(), key.size(), params) == 1;
    c.keyed = ok;
    c.key = key;
  } else {
    ok = EVP_MAC_init(c.ctx, nullptr, 0, nullptr) == 1;
  }
  std::size_t len = 0;
  ok = ok && EVP_MAC_update(c.ctx, msg, n) == 1 && EVP_MAC_final(c.ctx, mac, &len, 16) == 1 && len == 16;
  if (!ok) c.keyed = false;
  return ok;
}

}  // namespace emb::can
