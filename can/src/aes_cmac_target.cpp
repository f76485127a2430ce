// aesCmac() of the microcontroller build (issue 17): the software AES-128-CMAC, which the host's
// tests check against OpenSSL. A part with a hardware AES would put its driver here.
#include "emb/can/aes_cmac_software.hpp"
#include "emb/can/secoc.hpp"

namespace emb::can {

bool aesCmac(const SecOcKey& key, const std::uint8_t* msg, std::size_t n, std::uint8_t mac[16]) {
  aesCmacSoftware(key.data(), msg, n, mac);
  return true;
}

}  // namespace emb::can
